"""idvo.store (pure Python on h5py) against the C++ reader and sampler.

The stores are made with the CLI (``$IDVO synth`` + ``$IDVO prepare``, a few
seconds); ``$IDVO_SAMPLER_DUMP`` (tests/python/sampler_dump.cc) prints what
``dataset::SnippetStore`` and ``dataset::ShotSampler`` (augmentation disabled)
see, as JSON lines with the FNV-1a 64 hash of every frame and depth map. Run by
ctest as ``python.store`` (tests/python/store.cmake sets the environment).
"""

import functools
import json
import math
import os
import pickle
import shutil
import subprocess
import sys

import pytest

h5py = pytest.importorskip("h5py")
np = pytest.importorskip("numpy")

from idvo import store as st  # noqa: E402  (after the skips)

TOOLS = ("IDVO", "IDVO_SAMPLER_DUMP")


def _tool(name):
    path = os.environ.get(name)
    if not path or not os.path.exists(path):
        pytest.skip("{} is not set to a built binary (ctest sets it)".format(name))
    return path


@functools.lru_cache(maxsize=None)
def _fnv1a64(data):
    h = 0xCBF29CE484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return "{:016x}".format(h)


def fnv(array):
    return _fnv1a64(np.ascontiguousarray(array).tobytes())


def _run(*args):
    result = subprocess.run(args, capture_output=True, text=True)
    assert result.returncode == 0, "{} failed: {}".format(args, result.stderr)
    return result.stdout


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    """A folder of two stores: a.h5 (2 drives x 2 cameras, 30 frames, depth
    and poses) and b.h5 (1 drive x 2 cameras, 13 frames, poses, no depth),
    64x32, window 4."""
    idvo = _tool("IDVO")
    root = tmp_path_factory.mktemp("stores")
    folder = root / "stores"
    folder.mkdir()
    for name, drives, frames, seed, sensors in (("a", 2, 30, 1, "cam2,cam3,depth"),
                                                 ("b", 1, 13, 2, "cam2,cam3")):
        raw = root / ("raw_" + name)
        _run(idvo, "-q", "synth", "--out", str(raw), "--drives", str(drives),
             "--test-drives", "0", "--frames", str(frames), "--width", "310",
             "--height", "94", "--sensors", sensors, "--seed", str(seed))
        _run(idvo, "-q", "prepare", "--raw", str(raw), "--out", str(folder / (name + ".h5")),
             "--width", "64", "--height", "32", "--window", "4",
             "--report", str(root / (name + ".frames.csv")))
    return {"folder": str(folder), "a": str(folder / "a.h5"), "b": str(folder / "b.h5"),
            "root": root}


def dump(path, raw_dir=None, **options):
    """The C++ view of `path`: (store line, list of sample lines)."""
    args = [_tool("IDVO_SAMPLER_DUMP"), path]
    for key, value in options.items():
        if key == "shots":
            value = ",".join(str(v) for v in value)
        args += ["--" + key, str(value)]
    if raw_dir is not None:
        os.makedirs(raw_dir, exist_ok=True)
        args += ["--raw-dir", raw_dir]
    lines = [json.loads(line) for line in _run(*args).splitlines()]
    assert lines[0]["type"] == "store"
    assert all(line["type"] == "sample" for line in lines[1:])
    return lines[0], lines[1:]


def _floats(values):
    return np.array([math.nan if v is None else v for v in values], dtype=np.float64)


def _sampler_options(options):
    """The dump's options as ShotSampler/SnippetDataset keywords."""
    return {k: v for k, v in options.items() if k != "batches"}


# Sampler configurations: one lane per slot; spread lanes (more lanes than the batch) with a
# window longer than the store's; two shards; a subset of shots with a seed of 64 bits.
CONFIGS = {
    "lanes_equal_batch": ("a", dict(batch=2, lanes=0, seed=1, batches=30)),
    "spread_lanes": ("folder", dict(batch=3, lanes=7, window=5, seed=7, batches=30)),
    "shard0_of_2": ("folder", dict(batch=2, lanes=4, seed=3, shard=0, shards=2, batches=25)),
    "shard1_of_2": ("folder", dict(batch=2, lanes=4, seed=3, shard=1, shards=2, batches=25)),
    "shots_big_seed": ("folder", dict(batch=2, lanes=0, seed=2**64 - 1, shots=[0, 2, 4, 5],
                                      batches=20)),
}


@pytest.mark.parametrize("which", ["a", "folder"])
def test_shots_and_frames_match_the_cpp_reader(stores, which):
    header, _ = dump(stores[which], batches=0)
    s = st.SnippetStore(stores[which])
    assert (s.height, s.width, s.window) == (header["height"], header["width"], header["window"])
    assert s.tool_version == header["tool_version"] and s.options == header["options"]
    assert s.snippets.tolist() == header["snippets"]
    assert len(s.shots) == len(header["shots"]) == (4 if which == "a" else 6)
    files = [stores["a"]] if which == "a" else [stores["a"], stores["b"]]
    assert s.files == files
    for i, (shot, cpp) in enumerate(zip(s.shots, header["shots"])):
        assert shot.index == i
        assert shot.file == files[0 if i < 4 else 1]
        for key in ("name", "kind", "date", "drive", "camera", "depth_source", "frame_count"):
            assert getattr(shot, key) == cpp[key], (i, key)
        assert shot.intrinsics.tolist() == np.reshape(cpp["intrinsics"], (3, 3)).tolist()
        assert shot.timestamps_s.tolist() == cpp["timestamps_s"]
        assert shot.frame_ids.tolist() == cpp["frame_ids"]
        np.testing.assert_array_equal(shot.flow_px, _floats(cpp["flow_px"]))  # NaN == NaN here
        assert shot.has_poses and shot.poses.reshape(-1, 16).tolist() == cpp["poses"]
        assert shot.has_depth == (i < 4) == bool(cpp["depths_fnv"])
        frames = s.read_frames(i, 0, shot.frame_count)
        assert frames.dtype == np.uint8 and frames.shape == (shot.frame_count, 32, 64, 3)
        assert [fnv(f) for f in frames] == cpp["frames_fnv"]
        assert np.array_equal(s.read_frame(i, 3), frames[3])
        if shot.has_depth:
            depths = s.read_depths(i, 0, shot.frame_count)
            assert depths.dtype == np.float32 and depths.shape == (shot.frame_count, 32, 64)
            assert [fnv(d) for d in depths] == cpp["depths_fnv"]
            assert depths.max() > 0
        else:
            with pytest.raises(ValueError, match="holds no depth"):
                s.read_depth(i, 0)
    with pytest.raises(IndexError):
        s.read_frame(0, s.shots[0].frame_count)
    with pytest.raises(IndexError):
        s.read_frame(len(s.shots), 0)
    window = s.read_window(1, 5)
    assert window["frames"].shape == (4, 32, 64, 3)
    assert window["frame_ids"].tolist() == s.shots[1].frame_ids[5:9].tolist()
    assert np.array_equal(window["depths"][2], s.read_depth(1, 7))
    s.close()


def _check_items(items, samples, batch, header):
    """Dataset items (dicts, or rows of a collated batch) against the C++ samples."""
    header_shots = header["shots"]
    assert len(items) == len(samples)
    for k, (item, cpp) in enumerate(zip(items, samples)):
        where = "sample {} (batch {}, slot {})".format(k, cpp["batch"], cpp["slot"])
        assert (int(item["shot"]), int(item["start"]), int(item["lane"]),
                bool(item["continues"])) == (cpp["shot"], cpp["start"], cpp["lane"],
                                             cpp["continues"]), where
        assert int(item["batch"]) == cpp["batch"] == k // batch, where
        frames = np.asarray(item["frames"])
        assert frames.dtype == np.uint8, where
        assert [fnv(f) for f in frames] == cpp["frames_fnv"], where
        assert np.asarray(item["intrinsics"]).reshape(-1).tolist() == cpp["intrinsics"], where
        assert np.asarray(item["timestamps_s"]).tolist() == cpp["timestamps_s"], where
        ids = header_shots[cpp["shot"]]["frame_ids"]
        assert np.asarray(item["frame_ids"]).tolist() == ids[cpp["start"]:cpp["start"] + len(
            cpp["frames_fnv"])], where
        assert np.asarray(item["poses"]).reshape(-1, 16).tolist() == cpp["poses"], where
        if cpp["depths_fnv"]:
            assert bool(item["has_depth"]), where
            assert [fnv(d) for d in np.asarray(item["depths"])] == cpp["depths_fnv"], where
        elif "depths" in item:
            assert not bool(item["has_depth"]) and not np.asarray(item["depths"]).any(), where


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_sampler_matches_the_cpp_sampler(stores, name):
    which, options = CONFIGS[name]
    _, samples = dump(stores[which], **options)
    assert len(samples) == options["batches"] * options["batch"]
    s = st.SnippetStore(stores[which])
    sampler = st.ShotSampler(s, **_sampler_options(options))
    drawn, epochs = [], []
    for _ in range(options["batches"]):
        drawn += sampler.next_batch()
        epochs += [sampler.epochs] * options["batch"]
    assert [tuple(x) for x in drawn] == [(c["shot"], c["start"], c["lane"], c["continues"])
                                         for c in samples]
    assert epochs == [c["epochs"] for c in samples]
    assert sampler.samples == len(samples)
    # The configuration exercises what it names: passes wrap, lanes carry over, shards differ.
    assert sampler.epochs >= 1
    assert any(c["continues"] for c in samples) and not all(c["continues"] for c in samples)
    if "shots" in options:
        assert {c["shot"] for c in samples} == set(options["shots"])
    if options.get("lanes", 0) > options["batch"]:
        assert len({c["lane"] for c in samples}) == options["lanes"]


def test_random_sampler_configurations_match_the_cpp_sampler(stores):
    """Windows and passes of 12 seeded-random configurations (batch, lanes, window, seed, shards,
    shots); a configuration the C++ sampler refuses is refused with the same message."""
    import random

    rng = random.Random(12)
    opened = {k: st.SnippetStore(stores[k]) for k in ("a", "b", "folder")}
    refused = 0
    for _ in range(12):
        which = rng.choice(sorted(opened))
        s = opened[which]
        batch = rng.randint(1, 5)
        options = dict(batch=batch, lanes=rng.choice([0, batch, batch + rng.randint(1, 9)]),
                       window=rng.choice([0, 2, 5, 14]), seed=rng.getrandbits(64),
                       shards=rng.choice([1, 2, 3]))
        options["shard"] = rng.randrange(options["shards"])
        if rng.random() < 0.3:
            options["shots"] = sorted(rng.sample(range(len(s.shots)), min(3, len(s.shots))))
        args = [_tool("IDVO_SAMPLER_DUMP"), stores[which], "--batches", "30"]
        for key, value in options.items():
            args += ["--" + key, ",".join(map(str, value)) if key == "shots" else str(value)]
        result = subprocess.run(args, capture_output=True, text=True)
        try:
            sampler = st.ShotSampler(s, **options)
        except ValueError as e:
            assert result.returncode == 1 and str(e) in result.stderr, (options, result.stderr)
            refused += 1
            continue
        assert result.returncode == 0, (options, result.stderr)
        cpp = [json.loads(line) for line in result.stdout.splitlines()[1:]]
        drawn = []
        for _ in range(30):
            windows = sampler.next_batch()
            drawn += [tuple(x) + (sampler.epochs,) for x in windows]
        assert drawn == [(c["shot"], c["start"], c["lane"], c["continues"], c["epochs"])
                         for c in cpp], (which, options)
    assert 1 <= refused <= 4  # mostly samplers that draw, some refused


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_dataset_items_match_the_cpp_samples(stores, name, tmp_path):
    pytest.importorskip("torch")
    which, options = CONFIGS[name]
    raw = str(tmp_path / "raw") if name == "spread_lanes" else None
    header, samples = dump(stores[which], raw_dir=raw, **options)
    ds = st.SnippetDataset(stores[which], samples=len(samples), **_sampler_options(options))
    assert len(ds) == len(samples)
    items = [ds[i] for i in range(len(ds))]
    _check_items(items, samples, options["batch"], header)
    if raw is not None:  # the frames themselves, not only their hashes
        for item, cpp in zip(items, samples):
            with open(os.path.join(raw, "{}_{}.rgb".format(cpp["batch"], cpp["slot"])),
                      "rb") as f:
                assert f.read() == item["frames"].tobytes()


def test_dataloader_with_two_workers_gives_the_cpp_batches(stores):
    torch = pytest.importorskip("torch")
    which, options = CONFIGS["spread_lanes"]
    header, samples = dump(stores[which], **options)
    batch = options["batch"]
    ds = st.SnippetDataset(stores[which], samples=len(samples), **_sampler_options(options))
    first = ds[0]  # HDF5 files open in this process before the workers fork
    loader = torch.utils.data.DataLoader(ds, batch_size=batch, shuffle=False, num_workers=2)
    batches = list(loader)
    assert len(batches) == options["batches"]
    rows = []
    for b, got in enumerate(batches):
        assert got["frames"].dtype == torch.uint8
        assert tuple(got["frames"].shape) == (batch, 5, 32, 64, 3)
        assert got["intrinsics"].dtype == torch.float64
        assert got["batch"].tolist() == [b] * batch
        assert bool(got["has_depth"].any()) == bool(got["depths"].abs().sum() > 0)
        for k in range(batch):
            rows.append({key: value[k].numpy() for key, value in got.items()})
    _check_items(rows, samples, batch, header)
    assert any(not r["has_depth"] for r in rows) and any(r["has_depth"] for r in rows)
    assert np.array_equal(rows[0]["frames"], first["frames"])
    assert rows[0]["frame_ids"].tolist() == first["frame_ids"].tolist()


def test_default_length_is_about_one_pass(stores):
    pytest.importorskip("torch")
    s = st.SnippetStore(stores["folder"])
    ds = st.SnippetDataset(s, batch=3)
    # (30 - 4) // 3 + 1 = 9 windows in each of 4 shots, (13 - 4) // 3 + 1 = 4 in each of 2.
    assert len(ds) == 4 * 9 + 2 * 4 + 1 == st.default_samples(s, batch=3)
    sharded = st.SnippetDataset(s, batch=2, shard=1, shards=2)
    assert len(sharded) == 22
    assert ds.sample(len(ds) - 1) == tuple(ds[len(ds) - 1][k] for k in
                                           ("shot", "start", "lane", "continues"))
    with pytest.raises(IndexError):
        ds[len(ds)]


def test_float_frames_and_pickling(stores):
    torch = pytest.importorskip("torch")
    ds = st.SnippetDataset(stores["a"], batch=2, samples=6, frames="float")
    raw = st.SnippetDataset(stores["a"], batch=2, samples=6)
    item, plain = ds[5], raw[5]
    assert item["frames"].dtype == np.float32 and item["frames"].shape == (4, 3, 32, 64)
    expected = torch.from_numpy(plain["frames"]).permute(0, 3, 1, 2).float() / 127.5 - 1.0
    np.testing.assert_allclose(item["frames"], expected.numpy(), atol=1e-6)
    assert isinstance(ds, torch.utils.data.Dataset)
    again = pickle.loads(pickle.dumps(raw))
    assert np.array_equal(again[5]["frames"], plain["frames"])
    with pytest.raises(ValueError, match="augment=False is the only mode"):
        st.SnippetDataset(stores["a"], augment=True)


def _cpp_error(path):
    result = subprocess.run([_tool("IDVO_SAMPLER_DUMP"), str(path), "--batches", "0"],
                            capture_output=True, text=True)
    assert result.returncode == 1, result.stderr
    prefix = "idvo_sampler_dump: error: "
    assert result.stderr.startswith(prefix) and result.stderr.count("\n") == 1
    return result.stderr[len(prefix):].rstrip("\n")


def _broken_copy(stores, tmp_path, name, change):
    path = tmp_path / name
    shutil.copy(stores["a"], path)
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def test_bad_inputs_raise_one_line_errors_like_the_cpp_reader(stores, tmp_path):
    missing = tmp_path / "missing.h5"
    with pytest.raises(FileNotFoundError, match="missing.h5"):
        st.SnippetStore(missing)
    text = tmp_path / "text.h5"
    text.write_text("not a store\n")
    hdf5 = tmp_path / "other.h5"
    with h5py.File(hdf5, "w") as f:
        f.attrs["format"] = "something.else"
    empty = tmp_path / "empty"
    empty.mkdir()
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    shutil.copy(stores["a"], mixed / "a.h5")
    _broken_copy(stores, mixed, "b.h5", lambda f: f.attrs.modify("window", 3))
    cases = {
        "not hdf5": (text, "is not an HDF5 file"),
        "other format": (hdf5, "is not an idvo training store"),
        "version": (_broken_copy(stores, tmp_path, "v2.h5",
                                 lambda f: f.attrs.modify("format_version", 2)),
                    "has store format version 2"),
        "height": (_broken_copy(stores, tmp_path, "height.h5",
                                lambda f: f.attrs.modify("height", 16)),
                   "/shots/000000: frames is not [30, 16, 64, 3]"),
        "no dataset": (_broken_copy(stores, tmp_path, "no_ts.h5",
                                    lambda f: f.__delitem__("shots/000001/timestamps_s")),
                       "missing dataset timestamps_s"),
        "bad width": (_broken_copy(stores, tmp_path, "width.h5",
                                   lambda f: f.attrs.modify("width", 0)),
                      "attribute width is 0, expected 1..16384"),
        "empty folder": (empty, "is a folder without .h5 stores"),
        "mixed folder": (mixed, "the folder's first store"),
    }
    for case, (path, expected) in cases.items():
        with pytest.raises(ValueError) as error:
            st.SnippetStore(path)
        message = str(error.value)
        assert expected in message and "\n" not in message, (case, message)
        assert message.startswith(str(mixed / "b.h5") if case == "mixed folder" else str(path))
        assert message == _cpp_error(path), case  # the C++ reader's very line
    with pytest.raises(FileNotFoundError):
        st.SnippetDataset(missing)


def test_bad_sampler_options(stores):
    s = st.SnippetStore(stores["folder"])
    with pytest.raises(ValueError, match="--lanes must be 0 or at least the batch"):
        st.ShotSampler(s, batch=4, lanes=2)
    with pytest.raises(ValueError, match="shard 2 of 2 does not exist"):
        st.ShotSampler(s, shard=2, shards=2)
    with pytest.raises(ValueError, match="fewer than the sampler's 7 shards"):
        st.ShotSampler(s, shards=7)
    with pytest.raises(ValueError, match="has no shot of at least 31 frames"):
        st.ShotSampler(s, window=31)
    with pytest.raises(ValueError, match="batch must be at least 1"):
        st.ShotSampler(s, batch=0)
    # Windows longer than b.h5's shots: only a.h5's are drawn.
    sampler = st.ShotSampler(s, window=14)
    assert sampler.eligible_shots == [0, 1, 2, 3]


def _python(code):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env)


def test_import_needs_neither_torch_nor_the_extension():
    result = _python("import sys, idvo.store\n"
                     "assert 'torch' not in sys.modules, 'torch imported'\n"
                     "print('ok')")
    assert result.returncode == 0 and result.stdout == "ok\n", result.stderr
    # store.py on its own (outside the package): no torch, no idvo._idvo, no idvo package.
    result = _python("import importlib.util, sys\n"
                     "spec = importlib.util.spec_from_file_location('standalone_store', {!r})\n"
                     "m = importlib.util.module_from_spec(spec)\n"
                     "spec.loader.exec_module(m)\n"
                     "bad = [n for n in sys.modules if n == 'torch' or n.startswith('idvo')]\n"
                     "assert not bad, bad\n"
                     "print('ok')".format(st.__file__))
    assert result.returncode == 0 and result.stdout == "ok\n", result.stderr


def test_dataset_without_torch_is_a_clear_import_error():
    result = _python("import sys\n"
                     "sys.modules['torch'] = None\n"
                     "import idvo.store\n"
                     "s = idvo.store.ShotSampler\n"
                     "try:\n"
                     "    idvo.store.SnippetDataset\n"
                     "except ImportError as e:\n"
                     "    print(e)\n")
    assert result.returncode == 0, result.stderr
    assert "idvo.store.SnippetDataset needs PyTorch" in result.stdout
