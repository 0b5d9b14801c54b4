"""The idvo training store, read with h5py and numpy alone.

A store is the HDF5 file ``idvo prepare`` writes (layout version 1,
``schemas/snippet_store.schema.json``), or a folder of such files read as one
store, their shots one after the other in file-name order (as the C++
``dataset::SnippetStore``). Frames are stored as raw ``uint8 [N, H, W, 3]`` RGB
arrays, one deflate-compressed HDF5 chunk per frame, so reading one through
h5py gives exactly the bytes ``SnippetStore::ReadFrame`` returns: no image
decoding is involved.

This module imports neither torch nor the compiled extension ``idvo._idvo``.
``SnippetDataset``, a ``torch.utils.data.Dataset``, is created on first use
(``idvo.store.SnippetDataset``), which is when torch is imported.

Errors: a path that does not exist raises ``FileNotFoundError``; a file or
folder that is not a readable store (not HDF5, another format or version, a
layout the C++ reader refuses) raises ``ValueError`` with one line naming the
file and what was expected, as the C++ reader's ``InputError``.

    >>> from idvo import store
    >>> s = store.SnippetStore("train.h5")
    >>> s.shots[0].frame_count, s.shots[0].intrinsics
    >>> rgb = s.read_frame(0, 10)            # uint8 H x W x 3
    >>> ds = store.SnippetDataset("train.h5", batch=4, lanes=32, seed=1)
    >>> loader = torch.utils.data.DataLoader(ds, batch_size=4, num_workers=2)
"""

import collections
import json
import os

import h5py
import numpy as np

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "SampleIndex",
    "Shot",
    "ShotSampler",
    "SnippetStore",
    "default_samples",
    "open_store",
    "sample_index",
]  # and SnippetDataset, left out so that `from idvo.store import *` needs no torch

FORMAT = "idvo.snippet_store"
FORMAT_VERSION = 1

# The limits of a readable store (dataset/store.cc): a corrupted attribute must
# not size an allocation.
_MAX_SIDE = 1 << 14
_MAX_WINDOW = 1000
_MAX_SHOTS = 10_000_000

_MASK64 = (1 << 64) - 1


# --------------------------------------------------------------------- reader


class Shot:
    """One shot of a store: consecutive frames of one camera of one drive.

    The fields of the C++ ``dataset::ShotInfo`` and its ``ShotMeta``:

    index         the shot's number in the whole store (a folder counts on
                  from file to file), the ``shot`` of a sample
    name          its group in its file, ``"000012"`` (names repeat across
                  the files of a folder)
    file          the .h5 file that holds it
    kind          ``"kitti_raw"`` or ``"kitti_odometry"``
    date, drive   the raw date (raw only) and drive name or odometry sequence
    camera        the KITTI camera, 0..3
    intrinsics    float64 [3, 3], K at the stored size
    timestamps_s  float64 [N], seconds from the drive's first frame
    frame_ids     int64 [N], the frames' numbers in their drive or sequence
    flow_px       float64 [N], median flow against the previous input frame
                  (NaN for a drive's first frame)
    poses         float64 [N, 4, 4] world_from_cam, or None without truth
    depth_source  ``""`` (no depth), ``"synth_dense"`` or ``"velodyne"``
    """

    __slots__ = ("index", "name", "file", "kind", "date", "drive", "camera",
                 "intrinsics", "timestamps_s", "frame_ids", "flow_px", "poses",
                 "depth_source")

    def __init__(self, **fields):
        for key in self.__slots__:
            setattr(self, key, fields[key])

    @property
    def frame_count(self):
        """Number of frames, N."""
        return len(self.frame_ids)

    @property
    def has_depth(self):
        """Whether the shot holds ground-truth depth maps."""
        return bool(self.depth_source)

    @property
    def has_poses(self):
        """Whether the shot holds ground-truth poses."""
        return self.poses is not None

    def __len__(self):
        return self.frame_count

    def __repr__(self):
        return ("Shot(index={}, name={!r}, kind={!r}, drive={!r}, camera={}, "
                "frames={}, poses={}, depth={!r})").format(
                    self.index, self.name, self.kind, self.drive, self.camera,
                    self.frame_count, self.has_poses, self.depth_source)


def _fail(path, what):
    raise ValueError("{}: {}".format(path, what))


def _one_value(obj, name, path):
    """An attribute holding one value (a scalar or a one-element array)."""
    if name not in obj.attrs:
        _fail(path, "HDF5: missing attribute " + name)
    try:
        value = obj.attrs[name]
    except (OSError, TypeError, ValueError) as e:
        _fail(path, "HDF5: cannot read attribute {} ({})".format(name, e))
    if isinstance(value, np.ndarray):
        if value.size != 1:
            _fail(path, "HDF5: attribute {} does not hold one value".format(name))
        value = value.reshape(-1)[0]
    return value


def _read_string(obj, name, path):
    value = _one_value(obj, name, path)
    if isinstance(value, (bytes, np.bytes_)):
        value = bytes(value).split(b"\0", 1)[0].decode("utf-8", "replace")
    if not isinstance(value, str):
        _fail(path, "HDF5: attribute {} is not a string".format(name))
    return value


def _read_int(obj, name, path):
    value = _one_value(obj, name, path)
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, np.integer)):
        _fail(path, "HDF5: attribute {} is not an integer".format(name))
    return int(value)


def _read_bounded(obj, name, low, high, where, path):
    value = _read_int(obj, name, path)
    if value < low or value > high:
        _fail(path, "{}attribute {} is {}, expected {}..{}".format(
            where, name, value, low, high))
    return value


def _dataset(group, name, path):
    if name not in group:
        _fail(path, "HDF5: missing dataset " + name)
    obj = group[name]
    if not isinstance(obj, h5py.Dataset):
        _fail(path, "HDF5: {} is not a dataset".format(name))
    return obj


def _read_array(group, name, dtype, path):
    ds = _dataset(group, name, path)
    try:
        return np.asarray(ds[()], dtype=dtype).reshape(-1)
    except (OSError, TypeError, ValueError) as e:
        _fail(path, "HDF5: cannot read dataset {} ({})".format(name, e))


def _read_shot(shots, index, global_index, height, width, window, path):
    """One shot's metadata, checked as dataset/store.cc ReadShot checks it."""
    name = "{:06d}".format(index)
    where = "/shots/" + name

    def fail(what):
        _fail(path, where + ": " + what)

    if name not in shots or not isinstance(shots[name], h5py.Group):
        _fail(path, "HDF5: missing group " + name)
    group = shots[name]
    kind = _read_string(group, "kind", path)
    date = _read_string(group, "date", path)
    drive = _read_string(group, "drive", path)
    camera = _read_bounded(group, "camera", 0, 3, where + " ", path)
    k = _read_array(group, "intrinsics", np.float64, path)
    if k.size != 9:
        fail("intrinsics is not 3x3")
    k = k.reshape(3, 3)
    if not np.all(np.isfinite(k)) or not (k[0, 0] > 0.0) or not (k[1, 1] > 0.0):
        fail("intrinsics need finite values and positive focal lengths")
    timestamps = _read_array(group, "timestamps_s", np.float64, path)
    frame_ids = _read_array(group, "frame_ids", np.int64, path)
    flow = _read_array(group, "flow_px", np.float64, path)
    n = frame_ids.size
    if n < window:
        fail("{} frames, fewer than a window of {}".format(n, window))
    frames = _dataset(group, "frames", path)
    if tuple(frames.shape) != (n, height, width, 3):
        fail("frames is not [{}, {}, {}, 3] (its frame_ids' length and the "
             "file's frame size)".format(n, height, width))
    if frames.dtype != np.uint8:
        fail("frames is {}, expected uint8 RGB".format(frames.dtype))
    if timestamps.size != n or flow.size != n:
        fail("timestamps_s, frame_ids and flow_px differ in length")
    if not np.all(np.isfinite(timestamps)):
        fail("timestamps_s holds NaN or infinite values")
    depth_source = ""
    if "depth" in group:
        depth = group["depth"]
        if not isinstance(depth, h5py.Dataset) or "source" not in depth.attrs:
            fail("depth has no source attribute")
        depth_source = _read_string(depth, "source", path)
        if tuple(depth.shape) != (n, height, width):
            fail("depth is not [N, H, W] at the frames' size")
        if depth.dtype.kind != "f":
            fail("depth is {}, expected float32 metres".format(depth.dtype))
    poses = None
    if "poses" in group:
        p = _read_array(group, "poses", np.float64, path)
        if p.size != 16 * n:
            fail("poses is not [N, 4, 4]")
        if not np.all(np.isfinite(p)):
            fail("poses holds NaN or infinite values")
        poses = p.reshape(n, 4, 4)
    for a in (k, timestamps, frame_ids, flow) + ((poses,) if poses is not None else ()):
        a.setflags(write=False)
    return Shot(index=global_index, name=name, file=path, kind=kind, date=date,
                drive=drive, camera=camera, intrinsics=k, timestamps_s=timestamps,
                frame_ids=frame_ids, flow_px=flow, poses=poses,
                depth_source=depth_source)


def _store_files(folder):
    """The .h5 files of a folder store, in name order (hidden files left out)."""
    try:
        names = os.listdir(folder)
    except OSError as e:
        _fail(folder, "cannot list the folder: " + (e.strerror or str(e)))
    files = sorted(os.path.join(folder, n) for n in names
                   if n.endswith(".h5") and len(n) > 3 and not n.startswith("."))
    if not files:
        _fail(folder, "is a folder without .h5 stores (a store is a file, or a "
              "folder of stores of idvo prepare read as one)")
    return files


def _geometry(width, height, window, options):
    return "{}x{}, window {}, crop {}/{}".format(
        width, height, window, options.get("crop_top", 0),
        options.get("crop_bottom", 0))


class SnippetStore:
    """A training store (one .h5 file, or a folder of them read as one).

    Reads every shot's metadata at once and validates the layout as the C++
    reader does; frames and depth maps are read on demand. Safe to use in
    DataLoader workers: HDF5 files are (re)opened in each process that reads.

    Attributes: ``path``, ``files`` (the .h5 files, in order), ``height``,
    ``width``, ``window`` (the store's snippet length), ``options`` (the
    prepare options of the first file, a dict), ``tool_version``, ``shots``
    (list of :class:`Shot`), ``snippets`` (int64 [M, 2]: (shot, first frame)
    of every stored window, shots numbered across the whole store).
    """

    def __init__(self, path):
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(
                "{}: no such file or folder (expected an idvo training store: "
                "a .h5 file of idvo prepare, or a folder of them)".format(path))
        self.path = path
        self.files = []
        self.shots = []
        self.height = self.width = self.window = 0
        self.options = {}
        self.tool_version = ""
        self._shot_file = []
        self._handles = {}
        self._pid = os.getpid()
        snippets = []
        if os.path.isdir(path):
            for f in _store_files(path):
                snippets.append(self._add_file(f))
        else:
            snippets.append(self._add_file(path))
        self.snippets = np.concatenate(snippets).reshape(-1, 2)
        self.snippets.setflags(write=False)

    # One file's attributes, shots and snippets, appended (the first file sets
    # the frame size, window and options; the others must agree with it).
    def _add_file(self, path):
        first = not self.files
        if os.path.isdir(path):
            _fail(path, "is a directory, expected a file")
        if not os.path.exists(path):
            raise FileNotFoundError("{}: no such file".format(path))
        try:
            is_hdf5 = h5py.is_hdf5(path)
        except OSError:
            is_hdf5 = False
        if not is_hdf5:
            _fail(path, "is not an HDF5 file (or cannot be read)")
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            _fail(path, "HDF5: cannot open the file ({})".format(e))
        try:
            return self._read_file(f, path, first)
        finally:
            f.close()

    def _read_file(self, f, path, first):
        if "format" not in f.attrs or _read_string(f, "format", path) != FORMAT:
            _fail(path, 'is not an idvo training store (attribute format != "{}")'
                  .format(FORMAT))
        version = _read_int(f, "format_version", path)
        if version != FORMAT_VERSION:
            _fail(path, "has store format version {}, this idvo reads version {} "
                  "(run idvo prepare again)".format(version, FORMAT_VERSION))
        height = _read_bounded(f, "height", 1, _MAX_SIDE, "", path)
        width = _read_bounded(f, "width", 1, _MAX_SIDE, "", path)
        window = _read_bounded(f, "window", 1, _MAX_WINDOW, "", path)
        try:
            options = json.loads(_read_string(f, "options", path))
        except ValueError:
            options = None
        if not isinstance(options, dict):
            _fail(path, "attribute options is not a JSON object (the prepare options)")
        tool_version = _read_string(f, "tool_version", path)
        if first:
            self.height, self.width, self.window = height, width, window
            self.options, self.tool_version = options, tool_version
        else:
            mine = _geometry(width, height, window, options)
            theirs = _geometry(self.width, self.height, self.window, self.options)
            if mine != theirs:
                _fail(path, "holds frames {}, the folder's first store {} {} (the "
                      "stores of one folder are read as one)".format(
                          mine, self.files[0], theirs))
        self.files.append(path)
        file_index = len(self.files) - 1
        first_shot = len(self.shots)
        shot_count = _read_bounded(f, "shot_count", 0, _MAX_SHOTS, "", path)
        if first_shot + shot_count > _MAX_SHOTS:
            _fail(path, "the folder's stores hold more than 10^7 shots")
        if "shots" not in f or not isinstance(f["shots"], h5py.Group):
            _fail(path, "HDF5: missing group shots")
        shots = f["shots"]
        for i in range(shot_count):
            self.shots.append(_read_shot(shots, i, first_shot + i, self.height,
                                         self.width, self.window, path))
            self._shot_file.append(file_index)
        ds = _dataset(f, "snippets", path)
        try:
            flat = np.asarray(ds[()], dtype=np.int64)
        except (OSError, TypeError, ValueError) as e:
            _fail(path, "HDF5: cannot read dataset snippets ({})".format(e))
        if flat.size and (flat.ndim != 2 or flat.shape[1] != 2):
            _fail(path, "/snippets is not [M, 2]")
        flat = flat.reshape(-1, 2)
        for i, (shot, start) in enumerate(flat.tolist()):
            if (shot < 0 or shot >= shot_count or start < 0 or
                    start + self.window > self.shots[first_shot + shot].frame_count):
                _fail(path, "/snippets: entry {} ({}, {}) leaves its shot".format(
                    i, shot, start))
        flat = flat.copy()
        flat[:, 0] += first_shot
        return flat

    # ------------------------------------------------------------- reading

    def _group(self, shot):
        """The h5py group of shot `shot`, opened in this process."""
        if self._pid != os.getpid():  # a forked worker: never share HDF5 handles
            self._handles = {}
            self._pid = os.getpid()
        entry = self._handles.get(shot)
        if entry is None:
            file_index = self._shot_file[shot]
            key = ("file", file_index)
            f = self._handles.get(key)
            if f is None:
                f = h5py.File(self.files[file_index], "r")
                self._handles[key] = f
            entry = f["shots"][self.shots[shot].name]
            self._handles[shot] = entry
        return entry

    def _check(self, shot, start, count, what):
        if not 0 <= shot < len(self.shots):
            raise IndexError("{}: shot {} is out of range (the store has {} shots)"
                             .format(self.path, shot, len(self.shots)))
        n = self.shots[shot].frame_count
        if count < 0 or start < 0 or start + count > n:
            raise IndexError("{}: {} {}..{} of shot {} is out of range (it has {} "
                             "frames)".format(self.path, what, start,
                                              start + count - 1, shot, n))

    def read_frames(self, shot, start, count):
        """Frames start..start+count-1 of shot `shot`: uint8 [count, H, W, 3]."""
        shot, start, count = int(shot), int(start), int(count)
        self._check(shot, start, count, "frames")
        out = np.empty((count, self.height, self.width, 3), dtype=np.uint8)
        if count:
            self._group(shot)["frames"].read_direct(
                out, source_sel=np.s_[start:start + count])
        return out

    def read_frame(self, shot, index):
        """Frame `index` of shot `shot`: uint8 [H, W, 3], RGB, the bytes of
        the C++ ``SnippetStore::ReadFrame``."""
        return self.read_frames(shot, index, 1)[0]

    def has_depth(self, shot):
        """Whether shot `shot` holds ground-truth depth."""
        return 0 <= shot < len(self.shots) and self.shots[shot].has_depth

    def read_depths(self, shot, start, count):
        """Depth maps start..start+count-1 of shot `shot`: float32
        [count, H, W], metres along the optical axis, 0 = no depth. Raises
        ValueError when the shot holds no depth."""
        shot, start, count = int(shot), int(start), int(count)
        self._check(shot, start, count, "depth maps")
        if not self.has_depth(shot):
            _fail(self.path, "shot {} holds no depth".format(self.shots[shot].name))
        out = np.empty((count, self.height, self.width), dtype=np.float32)
        if count:
            self._group(shot)["depth"].read_direct(
                out, source_sel=np.s_[start:start + count])
        return out

    def read_depth(self, shot, index):
        """Depth map `index` of shot `shot`: float32 [H, W] (see read_depths)."""
        return self.read_depths(shot, index, 1)[0]

    def read_window(self, shot, start, window=None):
        """`window` consecutive frames of a shot (default: the store's window)
        with their metadata, as a dict: frames (uint8 [w, H, W, 3]),
        intrinsics (float64 [3, 3]), timestamps_s (float64 [w]), frame_ids
        (int64 [w]), and poses (float64 [w, 4, 4] world_from_cam) and depths
        (float32 [w, H, W]) when the shot has them."""
        shot, start = int(shot), int(start)
        w = self.window if window is None else int(window)
        frames = self.read_frames(shot, start, w)  # checks the range
        info = self.shots[shot]
        item = {
            "frames": frames,
            "intrinsics": info.intrinsics.copy(),
            "timestamps_s": info.timestamps_s[start:start + w].copy(),
            "frame_ids": info.frame_ids[start:start + w].copy(),
        }
        if info.has_poses:
            item["poses"] = info.poses[start:start + w].copy()
        if info.has_depth:
            item["depths"] = self.read_depths(shot, start, w)
        return item

    def close(self):
        """Closes the HDF5 files (the metadata stays; a later read reopens)."""
        if self._pid == os.getpid():
            for key, value in self._handles.items():
                if isinstance(key, tuple):
                    value.close()
        self._handles = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_handles"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._pid = os.getpid()

    def __repr__(self):
        return "SnippetStore({!r}: {} shots, {} frames of {}x{}, window {})".format(
            self.path, len(self.shots), sum(s.frame_count for s in self.shots),
            self.width, self.height, self.window)


def open_store(path):
    """Opens a store: a .h5 file of idvo prepare, or a folder of them."""
    return SnippetStore(path)


# -------------------------------------------------------------------- sampler


def _mix_seed(seed, stream):
    """A seed of its own for each (seed, stream): dataset/sampler.cc MixSeed."""
    z = (seed * 0x9E3779B97F4A7C15 + (stream + 1) * 0xD1B54A32D192ED03) & _MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return z ^ (z >> 31)


class _Rng:
    """SplitMix64, common/random.h ``idvo::Rng`` (Next only)."""

    __slots__ = ("state",)

    def __init__(self, seed):
        self.state = seed & _MASK64

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & _MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return z ^ (z >> 31)


def _shuffle(values, rng):
    """Fisher-Yates as dataset/sampler.cc Shuffle (``rng.Next() % i``)."""
    for i in range(len(values), 1, -1):
        j = rng.next() % i
        values[i - 1], values[j] = values[j], values[i - 1]


SampleIndex = collections.namedtuple("SampleIndex", "shot start lane continues")
SampleIndex.__doc__ = """One drawn window: shot (store-wide index), start (first
frame in the shot), lane (the lane that drew it: the trainer's LSTM state row),
continues (the lane's previous window was the one just before in this shot)."""


def _check_int(name, value, low=None):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError("sampler: {} must be an integer, not {!r}".format(name, value))
    value = int(value)
    if low is not None and value < low:
        raise ValueError("sampler: {} must be at least {}, not {}".format(name, low, value))
    return value


class ShotSampler:
    """The C++ ``dataset::ShotSampler`` with augmentation disabled, draw for
    draw: the same seed, batch, lanes, window, shots and shard give the same
    (shot, start, lane, continues) in the same order.

    Shots are drawn in a seeded random order (SplitMix64, Fisher-Yates); each
    lane walks its shot window after window, each window starting on the
    previous one's last frame, from a random offset in the first step; with
    more lanes than the batch (spread lanes) each batch advances `batch`
    distinct lanes drawn at random, and a newly drawn shot starts anywhere in
    it. With ``shards > 1`` shard `shard` walks, in its k-th pass, its share
    of the k-th permutation of all shots, with its generator seeded from
    (seed, shard), as data-parallel training does.

    `store` is a :class:`SnippetStore` (or anything with ``shots``, each with
    a ``frame_count``, ``window`` and ``path``). ``lanes=0`` is one lane per
    batch slot, ``window=0`` the store's window, ``shots=None`` every shot
    (otherwise only those store-wide shot indices, as ``SamplerOptions::shots``).
    Augmentation (random zoom, crop, brightness, contrast through OpenCV) is
    not replicated: its draws would also move the generator.
    """

    def __init__(self, store, batch=4, lanes=0, window=0, seed=1, shots=None,
                 shard=0, shards=1):
        batch = _check_int("batch", batch)
        lanes = _check_int("lanes", lanes, 0)
        window = _check_int("window", window, 0)
        seed = _check_int("seed", seed, 0)
        if seed > _MASK64:
            raise ValueError("sampler: seed must fit 64 bits, not {}".format(seed))
        shard = _check_int("shard", shard)
        shards = _check_int("shards", shards)
        path = getattr(store, "path", "")
        self._lengths = [int(s.frame_count) for s in store.shots]
        if window == 0:
            window = int(store.window)
        if batch < 1:
            raise ValueError("sampler: batch must be at least 1")
        if shards < 1 or shard < 0 or shard >= shards:
            raise ValueError("sampler: shard {} of {} does not exist".format(shard, shards))
        wanted = None if shots is None else {int(s) for s in shots}
        self._eligible = [i for i, n in enumerate(self._lengths)
                          if (not wanted or i in wanted) and n >= window]
        if not self._eligible:
            _fail(path, "has no shot of at least {} frames".format(window))
        if len(self._eligible) < shards:
            _fail(path, "has {} shots of at least {} frames, fewer than the sampler's "
                  "{} shards (one per worker unless --sampler-shards): each needs one"
                  .format(len(self._eligible), window, shards))
        if lanes == 0:
            lanes = batch
        if lanes < batch:
            raise ValueError("sampler: --lanes must be 0 or at least the batch "
                             "({})".format(batch))
        self.batch, self.lanes, self.window = batch, lanes, window
        self.seed, self.shard, self.shards = seed, shard, shards
        self._rng = _Rng(_mix_seed(seed, shard) if shards > 1 else seed)
        self._order = list(self._eligible)
        self._order_position = len(self._order)  # shuffle on the first draw
        self._passes = 0
        self._lane_shot = [-1] * lanes
        self._lane_next = [0] * lanes
        self.samples = 0  # windows drawn so far
        self.epochs = 0   # completed passes over the shots

    @property
    def eligible_shots(self):
        """The shots the sampler draws from (long enough, in store order)."""
        return list(self._eligible)

    def _draw_shot(self):
        if self._order_position >= len(self._order):
            if self.shards == 1:
                _shuffle(self._order, self._rng)
            else:  # this shard's share of the pass's permutation
                everything = list(self._eligible)
                _shuffle(everything, _Rng(_mix_seed(self.seed ^ 0x5BD1E995, self._passes)))
                self._order = everything[self.shard::self.shards]
            self._passes += 1
            self._order_position = 0
            if self.samples > 0:
                self.epochs += 1
        shot = self._order[self._order_position]
        self._order_position += 1
        return shot

    def next_batch(self):
        """The next batch: a list of `batch` :class:`SampleIndex`."""
        w = self.window
        lanes = self.lanes
        spread = lanes > self.batch
        chosen = list(range(lanes))
        if spread:  # a partial Fisher-Yates: `batch` distinct lanes, in random order
            for i in range(self.batch):
                j = i + self._rng.next() % (lanes - i)
                chosen[i], chosen[j] = chosen[j], chosen[i]
        out = []
        for index in chosen[:self.batch]:
            shot = self._lane_shot[index]
            start = self._lane_next[index]
            continues = shot >= 0
            if shot < 0 or start + w > self._lengths[shot]:
                shot = self._draw_shot()
                size = self._lengths[shot]
                span = size - w + 1 if spread else max(1, w - 1)
                start = self._rng.next() % span
                if start + w > size:
                    start = 0
                continues = False
                self._lane_shot[index] = shot
            out.append(SampleIndex(shot, start, index, continues))
            self.samples += 1
            # The next window starts on this one's last frame.
            self._lane_next[index] = start + w - 1
        return out

    def __iter__(self):
        while True:
            yield from self.next_batch()


def default_samples(store, batch=4, window=0, shots=None, shards=1):
    """The default length of a :class:`SnippetDataset`: about one pass.

    The windows a lane walks through each eligible shot from its first frame,
    ``(n - w) // (w - 1) + 1``, summed over the shots (a shard's share:
    divided by `shards`, rounded up), rounded up to whole batches. The
    sampler itself never stops: lanes start at random offsets and a pass
    ends when its last shot is drawn, not on a batch boundary, so this is one
    pass in number of windows, not to the window.
    """
    sampler = ShotSampler(store, batch=batch, window=window, shots=shots,
                          shard=0, shards=shards)
    w = sampler.window
    step = max(1, w - 1)
    total = sum((store.shots[i].frame_count - w) // step + 1
                for i in sampler.eligible_shots)
    total = -(-total // shards)
    return -(-total // batch) * batch


def sample_index(store, samples, batch=4, lanes=0, window=0, seed=1, shots=None,
                 shard=0, shards=1):
    """The first `samples` windows of the sampler's stream (see ShotSampler),
    as numpy arrays: shot, start, lane (int64), continues (bool) and batch
    (int64, the batch each sample belongs to: ``i // batch``)."""
    samples = _check_int("samples", samples, 0)
    sampler = ShotSampler(store, batch=batch, lanes=lanes, window=window, seed=seed,
                          shots=shots, shard=shard, shards=shards)
    drawn = []
    while len(drawn) < samples:
        drawn.extend(sampler.next_batch())
    drawn = drawn[:samples]
    index = {
        "shot": np.array([s.shot for s in drawn], dtype=np.int64),
        "start": np.array([s.start for s in drawn], dtype=np.int64),
        "lane": np.array([s.lane for s in drawn], dtype=np.int64),
        "continues": np.array([s.continues for s in drawn], dtype=bool),
        "batch": np.arange(samples, dtype=np.int64) // sampler.batch,
    }
    for a in index.values():
        a.setflags(write=False)
    return index


# -------------------------------------------------------------------- dataset

_DATASET_DOC = """Training windows of a store as the C++ trainer's sampler draws them.

    SnippetDataset(path, window=0, batch=4, lanes=0, seed=1, shots=None,
                   samples=None, shard=0, shards=1, frames="uint8",
                   depths=True, augment=False)

    A map-style ``torch.utils.data.Dataset``: item i is the i-th window of
    the C++ ``dataset::ShotSampler``'s stream for these options (see
    :class:`ShotSampler`), so ``DataLoader(ds, batch_size=batch,
    shuffle=False)``, with any ``num_workers``, gives the C++ sampler's
    batches in order: the same shots, starts, lanes and continues flags, the
    same frame bytes, intrinsics, timestamps, poses and depth maps. The
    (shot, start, lane, continues) of every item is computed when the
    dataset is created (``ds.index``); workers only read frames.

    `path` is a store file or folder, or a :class:`SnippetStore`.
    ``window=0`` is the store's window, ``lanes=0`` one lane per batch slot.
    `samples` is the dataset's length; by default about one pass over the
    eligible shots (see :func:`default_samples`), a whole number of batches.
    ``shard``/``shards`` give shard `shard`'s stream of data-parallel
    training (the C++ seeds: (seed, shard) for the generator, one shared
    permutation of the shots per pass).

    Augmentation is not replicated: ``augment=False`` is the only mode (the
    C++ sampler's random zoom and crop go through OpenCV's bilinear resize,
    which this pure-Python reader does not reproduce; its draws would also
    change the windows drawn). The matching C++ stream is the sampler's with
    ``augment.enabled = false`` (``idvo train`` without augmentation).

    Each item is a dict of numpy arrays and numbers (the default collate
    turns them into batched tensors):

    frames        uint8 [window, H, W, 3] RGB, the bytes the C++
                  ``SnippetStore::ReadFrame`` returns; with ``frames="float"``
                  float32 [window, 3, H, W], x / 127.5 - 1 computed with torch
                  as model/batch.cc ImageToTensor does
    intrinsics    float64 [3, 3], the shot's K
    timestamps_s  float64 [window], seconds
    frame_ids     int64 [window], the frames' numbers in their drive
    poses         float64 [window, 4, 4] world_from_cam (as stored), when any
                  eligible shot has poses; NaN for a shot without
    has_poses     bool, with poses
    depths        float32 [window, H, W] metres, 0 = none, when any eligible
                  shot has depth and ``depths=True``; zeros for a shot without
    has_depth     bool, with depths
    shot, start, lane, batch   int (store-wide shot index, first frame, lane,
                  the batch the item belongs to); continues  bool
    """


def _make_dataset_class():
    try:
        import torch
        import torch.utils.data
    except ImportError as e:
        raise ImportError(
            "idvo.store.SnippetDataset needs PyTorch (import torch failed: {}); "
            "install it (Debian: apt-get install python3-torch, or pip install "
            "torch). SnippetStore and ShotSampler work without it.".format(e)) from e

    class SnippetDataset(torch.utils.data.Dataset):
        __doc__ = _DATASET_DOC

        def __init__(self, path, window=0, batch=4, lanes=0, seed=1, shots=None,
                     samples=None, shard=0, shards=1, frames="uint8", depths=True,
                     augment=False):
            if augment:
                raise ValueError("SnippetDataset: augment=False is the only mode "
                                 "(the C++ sampler's augmentation is not replicated)")
            if frames not in ("uint8", "float"):
                raise ValueError('SnippetDataset: frames must be "uint8" or "float", '
                                 "not {!r}".format(frames))
            store = path if isinstance(path, SnippetStore) else SnippetStore(path)
            if samples is None:
                samples = default_samples(store, batch=batch, window=window,
                                          shots=shots, shards=shards)
            sampler = ShotSampler(store, batch=batch, lanes=lanes, window=window,
                                  seed=seed, shots=shots, shard=shard, shards=shards)
            self.store = store
            self.window = sampler.window
            self.batch = sampler.batch
            self.lanes = sampler.lanes
            self.seed, self.shard, self.shards = sampler.seed, sampler.shard, sampler.shards
            self.frames_format = frames
            self.index = sample_index(store, samples, batch=batch, lanes=lanes,
                                      window=window, seed=seed, shots=shots,
                                      shard=shard, shards=shards)
            eligible = [store.shots[i] for i in sampler.eligible_shots]
            self.with_poses = any(s.has_poses for s in eligible)
            self.with_depth = bool(depths) and any(s.has_depth for s in eligible)
            store.close()  # no HDF5 handle crosses into forked workers

        def __len__(self):
            return len(self.index["shot"])

        def sample(self, i):
            """The SampleIndex of item `i` (no frame read)."""
            return SampleIndex(int(self.index["shot"][i]), int(self.index["start"][i]),
                               int(self.index["lane"][i]), bool(self.index["continues"][i]))

        def __getitem__(self, i):
            if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
                raise TypeError("SnippetDataset index must be an integer, not {!r}".format(i))
            n = len(self)
            i = int(i)
            if i < 0:
                i += n
            if not 0 <= i < n:
                raise IndexError("SnippetDataset index {} out of range ({} items)".format(i, n))
            s = self.sample(i)
            w = self.window
            info = self.store.shots[s.shot]
            frames = self.store.read_frames(s.shot, s.start, w)
            if self.frames_format == "float":
                frames = (torch.from_numpy(frames).permute(0, 3, 1, 2).to(torch.float32)
                          .div(127.5).sub(1.0).contiguous().numpy())
            item = {
                "frames": frames,
                "intrinsics": info.intrinsics.copy(),
                "timestamps_s": info.timestamps_s[s.start:s.start + w].copy(),
                "frame_ids": info.frame_ids[s.start:s.start + w].copy(),
                "shot": s.shot,
                "start": s.start,
                "lane": s.lane,
                "continues": s.continues,
                "batch": int(self.index["batch"][i]),
            }
            if self.with_poses:
                if info.has_poses:
                    item["poses"] = info.poses[s.start:s.start + w].copy()
                else:
                    item["poses"] = np.full((w, 4, 4), np.nan)
                item["has_poses"] = info.has_poses
            if self.with_depth:
                if info.has_depth:
                    item["depths"] = self.store.read_depths(s.shot, s.start, w)
                else:
                    item["depths"] = np.zeros((w, self.store.height, self.store.width),
                                              dtype=np.float32)
                item["has_depth"] = info.has_depth
            return item

        def __repr__(self):
            return ("SnippetDataset({!r}: {} windows of {} frames, batch {}, lanes {}, "
                    "seed {}, shard {}/{})").format(self.store.path, len(self), self.window,
                                                    self.batch, self.lanes, self.seed,
                                                    self.shard, self.shards)

    SnippetDataset.__module__ = __name__
    SnippetDataset.__qualname__ = "SnippetDataset"
    return SnippetDataset


def __getattr__(name):
    # PEP 562: SnippetDataset subclasses torch's Dataset, so it is built (and torch
    # imported) on first access; the same class afterwards, so that pickling works.
    if name == "SnippetDataset":
        cls = _make_dataset_class()
        globals()["SnippetDataset"] = cls
        return cls
    raise AttributeError("module {!r} has no attribute {!r}".format(__name__, name))


def __dir__():
    return sorted(set(globals()) | {"SnippetDataset"})
