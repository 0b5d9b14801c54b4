"""idvo's pose evaluation from Python against `idvo evaluate pose --json`, number for number.

Real data from ../shared/data (KITTI 00 ground truth with ORB-SLAM2's estimate, the 13-column
kitti-odom-eval examples, a TUM RGB-D sequence); skipped with a message when it is absent.
"""

import json
import os
import pathlib
import subprocess
import threading
import warnings

import numpy as np
import pytest

import idvo

SOURCE = pathlib.Path(os.environ.get("IDVO_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
SHARED = pathlib.Path(os.environ.get("IDVO_SHARED_DATA", SOURCE.parent / "shared" / "data"))
CLI = os.environ.get("IDVO", "idvo")

needs_data = pytest.mark.skipif(
    not SHARED.is_dir(), reason=f"real data not found at {SHARED} (set IDVO_SHARED_DATA)")

POSES = SHARED / "kitti" / "odometry" / "poses"
KITTI_00 = (str(POSES / "00.txt"), str(SHARED / "trajectories" / "kitti_00" / "KITTI_00_ORB.txt"))
EXAMPLE_09 = (str(POSES / "09.txt"),
              str(SHARED / "trajectories" / "kitti_odom_eval_examples" / "example_0" / "09.txt"))
TUM = (str(SHARED / "tum" / "freiburg1_xyz-groundtruth.txt"),
       str(SHARED / "tum" / "freiburg1_xyz-ORB_kf_mono.txt"))


def run_cli(tmp_path, *args):
    """`idvo evaluate pose ... --json` -> (document or None, stderr)."""
    out = tmp_path / f"cli-{len(list(tmp_path.iterdir()))}.json"
    proc = subprocess.run([CLI, "evaluate", "pose", *map(str, args), "--json", str(out)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        return None, proc.stderr
    return json.loads(out.read_text()), proc.stderr


def cli_error(stderr):
    line = [l for l in stderr.splitlines() if l.startswith("idvo: error: ")][-1]
    return line[len("idvo: error: "):]


@needs_data
@pytest.mark.parametrize("preset", sorted(idvo.pose_presets()))
@pytest.mark.parametrize("case", [KITTI_00, EXAMPLE_09, TUM], ids=["kitti00-orb", "kitti13", "tum"])
def test_every_preset_equals_the_cli(tmp_path, preset, case):
    gt, pred = case
    doc, stderr = run_cli(tmp_path, "--gt", gt, "--pred", pred, "--preset", preset)
    if doc is None:  # the CLI refuses this pair under this preset: so does Python, in its words
        with pytest.raises(ValueError) as error:
            idvo.evaluate_pose(gt, pred, preset=preset)
        assert str(error.value) == cli_error(stderr)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = idvo.evaluate_pose(gt, pred, preset=preset)
        whole = idvo.evaluate_pose(gt, pred, preset=preset, document=True)
    assert result == doc["sequences"][0]
    assert whole == doc
    assert "snippet_ate" in result


@needs_data
def test_settings_are_named_as_the_flags(tmp_path):
    gt, pred = KITTI_00
    doc, _ = run_cli(tmp_path, "--gt", gt, "--pred", pred, "--align", "se3", "--delta", "100",
                     "--delta-unit", "m", "--lengths", "100,200", "--step", "5",
                     "--kitti-precision", "float32", "--window", "3")
    result = idvo.evaluate_pose(gt, pred, align="se3", delta=100, delta_unit="m",
                                lengths=[100, 200], step=5, kitti_precision="float32", window=3)
    assert result == doc["sequences"][0]
    assert result["rpe"]["delta"] == 100 and result["rpe"]["delta_unit"] == "m"
    # A preset refined by a setting, as on the command line.
    doc, _ = run_cli(tmp_path, "--gt", gt, "--pred", pred, "--preset", "kitti-devkit", "--step", "1")
    assert idvo.evaluate_pose(gt, pred, preset="kitti-devkit", step=1) == doc["sequences"][0]


@needs_data
def test_many_sequences_are_pooled_as_the_cli_pools_them(tmp_path):
    folder = SHARED / "trajectories" / "kitti_odom_eval_examples" / "example_1"
    doc, _ = run_cli(tmp_path, "--gt-dir", POSES, "--pred-dir", folder, "--sequences", "09,10",
                     "--preset", "kitti-odom-eval-7dof")
    gts = {s: os.path.join(str(POSES), f"{s}.txt") for s in ("09", "10")}
    preds = {s: os.path.join(str(folder), f"{s}.txt") for s in ("09", "10")}
    result = idvo.evaluate_pose(gts, preds, preset="kitti-odom-eval-7dof")
    assert result == doc
    assert result["pooled"]["kitti"]["segments"] == sum(
        s["kitti"]["segments"] for s in result["sequences"])
    listed = idvo.evaluate_pose(list(gts.values()), list(preds.values()),
                                preset="kitti-odom-eval-7dof")
    assert listed == doc  # names default to the ground truths' stems, as the CLI's


def metrics_only(result):
    """The metric families of a sequence dict (its inputs and file names name files or arrays)."""
    drop = {"ground_truth", "prediction", "name", "csv_files"}
    return {k: v for k, v in result.items() if k not in drop}


@needs_data
def test_arrays_and_paths_give_identical_results():
    gt, pred = KITTI_00
    times = str(SHARED / "kitti" / "odometry" / "sequences" / "00" / "times.txt")
    by_path = idvo.evaluate_pose(gt, pred)
    assert by_path["time_steps"] == {"source": "times.txt", "path": times}
    gt_rows, pred_rows = np.loadtxt(gt), np.loadtxt(pred)
    by_array = idvo.evaluate_pose(gt_rows, pred_rows, times=times)
    assert metrics_only(by_array) == metrics_only(by_path)
    assert by_array["ground_truth"]["path"] == "<gt array>"
    assert by_array["ground_truth"]["poses"] == len(gt_rows)

    # N x 4 x 4 and N x 3 x 4 alike; a strided (non-contiguous) view gives the same numbers.
    square = np.tile(np.eye(4), (len(pred_rows), 1, 1))
    square[:, :3, :] = pred_rows.reshape(-1, 3, 4)
    assert metrics_only(idvo.evaluate_pose(gt_rows, square, times=times)) == metrics_only(by_path)
    wide = np.zeros((len(pred_rows), 4, 8))
    wide[:, :, ::2] = square
    strided = wide[:, :, ::2]
    assert not strided.flags["C_CONTIGUOUS"]
    assert metrics_only(idvo.evaluate_pose(gt_rows, strided, times=times)) == metrics_only(by_path)
    fortran = np.asfortranarray(pred_rows)
    assert metrics_only(idvo.evaluate_pose(gt_rows, fortran, times=times)) == metrics_only(by_path)

    # float32 is converted exactly: the same as its float64 copy, never something else.
    as32 = pred_rows.astype(np.float32)
    a = idvo.evaluate_pose(gt_rows, as32)
    b = idvo.evaluate_pose(gt_rows, as32.astype(np.float64))
    assert metrics_only(a) == metrics_only(b)

    # Trajectory objects, read or built, are the same poses.
    t = idvo.read_trajectory(pred)
    assert t.format == "kitti" and len(t) == len(pred_rows) and t.stamps is None
    assert np.array_equal(t.poses[:, :3, :].reshape(-1, 12), pred_rows)
    assert np.array_equal(t.frame_ids, np.arange(len(t)))
    assert not t.poses.flags["WRITEABLE"]
    assert metrics_only(idvo.evaluate_pose(idvo.read_trajectory(gt), t, times=times)) == \
        metrics_only(by_path)


@needs_data
def test_stamped_arrays_pair_by_time_like_tum_files():
    gt, pred = TUM
    by_path = idvo.evaluate_pose(gt, pred, preset="tum-rgbd-ate")
    tg, tp = idvo.read_trajectory(gt), idvo.read_trajectory(pred)
    assert tg.format == "tum" and tg.stamps is not None
    built = idvo.Trajectory(np.array(tp.poses), stamps=np.array(tp.stamps))
    result = idvo.evaluate_pose(tg, built, preset="tum-rgbd-ate")
    assert result["matching"] == by_path["matching"]
    assert metrics_only(result) == metrics_only(by_path)


@needs_data
def test_relative_and_extrinsic_imports_match_the_cli(tmp_path):
    gt = KITTI_00[0]
    poses = idvo.read_trajectory(gt).poses
    relative = np.linalg.inv(poses[:-1]) @ poses[1:]  # cam_i_from_cam_{i+1}
    path = tmp_path / "relative.txt"
    np.savetxt(path, relative[:, :3, :].reshape(-1, 12), fmt="%.17g")
    doc, _ = run_cli(tmp_path, "--gt", gt, "--pred", path, "--relative", "matrix")
    result = idvo.evaluate_pose(gt, str(path), relative="matrix")
    assert result == doc["sequences"][0]
    assert result["import_notes"] and "relative poses" in result["import_notes"][0]
    chained = idvo.read_trajectory(path, relative="matrix")
    assert len(chained) == len(poses) and chained.notes == result["import_notes"]
    # Chained from the identity, each step projected onto SO(3): within 1 mm after 3.7 km.
    assert np.abs(chained.poses - poses).max() < 1e-3

    calib = SHARED / "kitti" / "odometry" / "sequences" / "00" / "calib.txt"
    spec = f"{calib}:Tr"
    doc, _ = run_cli(tmp_path, "--gt", gt, "--pred", KITTI_00[1], "--extrinsic", spec)
    result = idvo.evaluate_pose(gt, KITTI_00[1], extrinsic=spec)  # FILE:KEY, as the CLI's
    assert result == doc["sequences"][0]
    assert result["import_notes"] == [f"extrinsic {spec} applied (conjugate)"]


@needs_data
def test_snippet_ate_and_kitti_errors_return_their_arrays():
    gt, pred = KITTI_00
    full = idvo.evaluate_pose(gt, pred)
    ate = idvo.snippet_ate(gt, pred, window=5)
    assert {k: ate[k] for k in full["snippet_ate"]} == full["snippet_ate"]
    assert len(ate["ate"]) == ate["windows"] == len(ate["first_frame"]) == len(ate["scale"])
    assert ate["first_frame"][0] == 0 and np.all(np.diff(ate["first_frame"]) == 1)
    assert np.isclose(np.mean(ate["ate"]), ate["mean"], rtol=1e-12)
    assert np.isclose(np.std(ate["ate"]), ate["std"], rtol=1e-9)

    k = idvo.kitti_errors(gt, pred)
    assert {key: k[key] for key in full["kitti"]} == full["kitti"]
    assert len(k["t_err"]) == k["segments"]
    assert np.isclose(np.mean(k["t_err"]) * 100, k["t_rel_pct"], rtol=1e-12)
    assert set(np.unique(k["length_m"])) <= {100.0, 200, 300, 400, 500, 600, 700, 800}
    assert np.all(k["last_frame"] > k["first_frame"])
    aligned = idvo.kitti_errors(gt, pred, preset="kitti-odom-eval-7dof")
    assert aligned["unaligned"]["t_rel_pct"] != aligned["t_rel_pct"]


@needs_data
def test_errors_carry_the_cli_message(tmp_path):
    gt = KITTI_00[0]
    missing = tmp_path / "missing.txt"
    _, stderr = run_cli(tmp_path, "--gt", gt, "--pred", missing)
    with pytest.raises(FileNotFoundError) as error:
        idvo.evaluate_pose(gt, missing)
    assert str(error.value) == cli_error(stderr)

    bad = tmp_path / "bad.txt"
    lines = pathlib.Path(gt).read_text().splitlines()
    lines[7] = "1 0 0 0 0 1 0 0 0 0 x 0"
    bad.write_text("\n".join(lines) + "\n")
    _, stderr = run_cli(tmp_path, "--gt", gt, "--pred", bad)
    with pytest.raises(ValueError) as error:
        idvo.evaluate_pose(gt, str(bad))
    assert str(error.value) == cli_error(stderr)
    assert str(error.value).startswith(f"{bad}:8:")

    with pytest.raises(idvo.SettingError) as error:
        idvo.evaluate_pose(gt, gt, alignn="none")
    assert isinstance(error.value, TypeError) and isinstance(error.value, ValueError)
    assert "alignn" in str(error.value) and "delta_unit" in str(error.value)
    for name in idvo.pose_settings():
        assert name in str(error.value)
    with pytest.raises(ValueError, match="align must be one of"):
        idvo.evaluate_pose(gt, gt, align="sim4")
    with pytest.raises(ValueError, match="--window must be an integer >= 2"):
        idvo.evaluate_pose(gt, gt, window=1)
    with pytest.raises(TypeError, match="window must be an integer"):
        idvo.evaluate_pose(gt, gt, window=2.5)
    with pytest.raises(ValueError, match="unknown pose preset|preset"):
        idvo.evaluate_pose(gt, gt, preset="kitti")


def test_arrays_are_checked_like_files():
    eye = np.tile(np.eye(4), (10, 1, 1))
    eye[:, 2, 3] = np.arange(10)
    with pytest.raises(ValueError, match="N x 4 x 4, N x 3 x 4 or N x 12"):
        idvo.Trajectory(np.zeros((10, 5, 4)))
    with pytest.raises(ValueError, match="real numbers"):
        idvo.Trajectory(eye.astype(np.complex128))
    broken = eye.copy()
    broken[3, 0, 0] = 2.0
    with pytest.raises(ValueError, match="pose 3: the 3x3 part is not a rotation"):
        idvo.evaluate_pose(eye, broken)
    broken = eye.copy()
    broken[4, 1, 3] = np.nan
    with pytest.raises(ValueError, match="pose 4 holds a NaN"):
        idvo.Trajectory(broken)
    with pytest.raises(ValueError, match="timestamp .* does not increase"):
        idvo.Trajectory(eye, stamps=np.zeros(10))
    with pytest.raises(ValueError, match="stamps must be a 1-D array of 10"):
        idvo.Trajectory(eye, stamps=np.arange(9.0))
    with pytest.raises(ValueError, match="frame_ids must be integers"):
        idvo.Trajectory(eye, frame_ids=np.arange(10.0))
    t = idvo.Trajectory(eye, frame_ids=np.arange(10) * 2)
    assert t.format == "kitti13" and list(t.frame_ids) == list(range(0, 20, 2))
    with pytest.raises(ValueError, match="lists of the same length"):
        idvo.evaluate_pose([eye, eye], [eye])
    with pytest.raises(ValueError, match="relative form applies to reading a file"):
        idvo.evaluate_pose(eye, eye, relative="matrix")


def test_a_straight_drive_scores_as_expected():
    # 60 m at 1 m per frame; the prediction 2 % too long: scale-aligned snippets are exact.
    gt = np.tile(np.eye(4), (61, 1, 1))
    gt[:, 2, 3] = np.arange(61.0)
    pred = gt.copy()
    pred[:, 2, 3] *= 1.02
    r = idvo.evaluate_pose(gt, pred)
    assert r["snippet_ate"]["windows"] == 57
    assert r["snippet_ate"]["mean"] < 1e-12
    assert r["ape"]["translation_m"]["rmse"] < 1e-9  # Sim(3) removes the scale
    assert r["ape_unaligned"]["translation_m"]["max"] == pytest.approx(1.2)


@needs_data
def test_concurrent_calls_release_the_gil_and_agree():
    gt, pred = KITTI_00
    expected = idvo.evaluate_pose(gt, pred)
    results = [None] * 4
    ticks = []
    stop = threading.Event()

    def tick():  # runs only while the evaluations let go of the GIL
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.001)

    def work(i):
        results[i] = idvo.evaluate_pose(gt, pred)

    ticker = threading.Thread(target=tick)
    ticker.start()
    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stop.set()
    ticker.join()
    assert all(r == expected for r in results)
    assert ticks


def test_warnings_become_python_warnings(tmp_path):
    # Stamps of which only a third pair with the ground truth: the CLI warns, Python too.
    gt = np.tile(np.eye(4), (30, 1, 1))
    gt[:, 2, 3] = np.arange(30.0)
    stamps = np.arange(30) * 0.1
    pred_stamps = stamps.copy()
    pred_stamps[10:] += 5.0
    g = idvo.Trajectory(gt, stamps=stamps)
    p = idvo.Trajectory(gt, stamps=pred_stamps)
    with pytest.warns(UserWarning, match="pair with the ground truth"):
        idvo.evaluate_pose(g, p)


def test_importing_idvo_loads_neither_torch_nor_opencv():
    code = ("import sys, idvo; bad = [m for m in ('torch', 'idvo._idvo_depth', 'h5py') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    proc = subprocess.run([os.sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    maps = subprocess.run([os.sys.executable, "-c",
                           "import idvo; print(open('/proc/self/maps').read())"],
                          capture_output=True, text=True).stdout
    assert "libopencv" not in maps and "libhdf5" not in maps and "libtorch" not in maps
