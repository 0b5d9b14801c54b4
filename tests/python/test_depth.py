"""idvo.evaluate_depth against `idvo evaluate depth --json` on a generated KITTI raw drive."""

import json
import os
import subprocess

import numpy as np
import pytest

import idvo

CLI = os.environ.get("IDVO", "idvo")


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """A small generated test drive (KITTI raw layout, Eigen list) and a prediction file."""
    root = tmp_path_factory.mktemp("depth")
    subprocess.run([CLI, "-q", "synth", "--out", str(root / "raw"), "--drives", "1",
                    "--test-drives", "1", "--frames", "10", "--width", "208", "--height", "64",
                    "--test-frames", "5", "--velodyne-beam-step", "4",
                    "--velodyne-azimuth-step", "0.5", "--moving-cars", "0",
                    "--sensors", "cam2,velodyne"], check=True, capture_output=True)
    pred = np.random.default_rng(1).uniform(5, 30, (5, 32, 104)).astype(np.float32)
    np.save(root / "pred.npy", pred)
    return root, pred


def run_cli(root, *args, fails=False):
    """The CLI's document; with `fails`, its error line (or None when it succeeded)."""
    out = root / f"cli-{len(list(root.glob('cli-*.json')))}.json"
    proc = subprocess.run([CLI, "evaluate", "depth", *map(str, args), "--json", str(out)],
                          capture_output=True, text=True)
    if proc.returncode != 0 and fails:
        return proc.stderr.strip().splitlines()[-1][len("idvo: error: "):]
    assert proc.returncode == 0, proc.stderr
    return None if fails else json.loads(out.read_text())


def without_inputs(doc):
    """The document but the names of the predictions (a path, or an array)."""
    doc = {k: v for k, v in doc.items() if k not in ("per_image", "inputs")}
    doc["settings"] = {k: v for k, v in doc["settings"].items() if k != "predictions"}
    return doc


def test_paths_equal_the_cli_for_every_preset(drive):
    root, pred = drive
    raw, depth = str(root / "raw"), str(root / "pred.npy")
    disparity = str(root / "disp.npy")
    np.save(disparity, 1.0 / pred)
    for preset in sorted(idvo.depth_presets()):
        for path, is_disparity in ((depth, False), (disparity, True)):
            flags = ["--disparity"] if is_disparity else []
            args = ("--data", raw, "--pred", path, "--preset", preset, *flags)
            message = run_cli(root, *args, fails=True)
            if message is not None:  # refused by this preset (monodepth2 wants disparities)
                with pytest.raises(ValueError) as error:
                    idvo.evaluate_depth(path, raw, preset=preset, disparity=is_disparity)
                assert str(error.value) == message
                continue
            doc = run_cli(root, *args)
            result = idvo.evaluate_depth(path, raw, preset=preset, disparity=is_disparity)
            assert {k: v for k, v in result.items() if k != "per_image"} == doc, preset
            assert result["settings"]["preset"] == preset


def test_arrays_equal_files_and_settings_are_named_as_the_flags(drive):
    root, pred = drive
    raw = str(root / "raw")
    doc = run_cli(root, "--data", raw, "--pred", root / "pred.npy", "--crop", "eigen",
                  "--scaling", "none", "--max-depth", "50", "--gt-duplicates", "sfmlearner")
    result = idvo.evaluate_depth(pred, raw, crop="eigen", scaling="none", max_depth=50,
                                 gt_duplicates="sfmlearner")
    assert without_inputs(result) == without_inputs(doc)
    assert result["inputs"]["predictions"] == "<pred array 5 x 32 x 104>"
    assert result["settings"]["crop"] == "eigen" and result["metrics"]["abs_rel"] > 0
    # A preset's own refusal, in the CLI's words.
    message = run_cli(root, "--data", raw, "--pred", root / "pred.npy", "--preset", "monodepth2",
                      fails=True)
    with pytest.raises(ValueError) as error:
        idvo.evaluate_depth(pred, raw, preset="monodepth2")
    assert str(error.value) == message

    # float64 and strided arrays are converted once: the same numbers.
    base = without_inputs(idvo.evaluate_depth(pred, raw))
    assert without_inputs(idvo.evaluate_depth(pred.astype(np.float64), raw)) == base
    wide = np.zeros((5, 32, 208), np.float32)
    wide[:, :, ::2] = pred
    assert without_inputs(idvo.evaluate_depth(wide[:, :, ::2], raw)) == base

    # Disparities, inverted as the CLI inverts them.
    np.save(root / "disp.npy", 1.0 / pred)
    doc = run_cli(root, "--data", raw, "--pred", root / "disp.npy", "--disparity")
    assert without_inputs(idvo.evaluate_depth(1.0 / pred, raw, disparity=True)) == \
        without_inputs(doc)


def test_a_ground_truth_cache_and_the_per_image_arrays(drive):
    root, pred = drive
    raw, cache = str(root / "raw"), root / "gt.h5"
    if not cache.exists():
        run_cli(root, "--data", raw, "--pred", root / "pred.npy", "--export-gt", cache)
    doc = run_cli(root, "--gt-cache", cache, "--pred", root / "pred.npy")
    result = idvo.evaluate_depth(pred, str(cache))
    assert without_inputs(result) == without_inputs(doc)
    per = result["per_image"]
    assert len(per["abs_rel"]) == result["images"]["scored"] == 5
    assert list(per["index"]) == [0, 1, 2, 3, 4]
    assert per["name"][0].endswith("0000000001.png")
    assert np.isclose(np.mean(per["abs_rel"]), result["metrics"]["abs_rel"], rtol=1e-12)
    assert np.all(per["pixels"] > 0)


def test_bad_predictions_are_refused_with_the_cli_message(drive):
    root, pred = drive
    raw = str(root / "raw")
    bad = pred.copy()
    bad[2, 3, 4] = np.nan
    with pytest.raises(ValueError, match=r"prediction 2 \(.*0000000005.png\) holds a NaN or "
                                         r"infinite depth at row 3, column 4"):
        idvo.evaluate_depth(bad, raw)
    with pytest.raises(ValueError, match="holds 4 predictions but the file list has 5"):
        idvo.evaluate_depth(pred[:4], raw)
    with pytest.raises(ValueError, match="float array"):
        idvo.evaluate_depth(pred.astype(np.int32), raw)
    with pytest.raises(ValueError, match="N x H x W"):
        idvo.evaluate_depth(pred[0], raw)
    with pytest.raises(FileNotFoundError):
        idvo.evaluate_depth(str(root / "missing.npy"), raw)
    with pytest.raises(idvo.SettingError, match="valid: .*crop"):
        idvo.evaluate_depth(pred, raw, cropp="eigen")
    with pytest.raises(ValueError, match="crop"):
        idvo.evaluate_depth(pred, raw, crop="square")
