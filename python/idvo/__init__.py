"""idvo from Python: the evaluator of `idvo evaluate pose|depth` and the training store.

    import idvo
    r = idvo.evaluate_pose("poses/00.txt", "orb_slam2/00.txt", preset="kitti-devkit")
    r["kitti"]["t_rel_pct"]          # the same number as `idvo evaluate pose --json`

Every result is the dict form of the CLI's JSON document (schemas/pose_metrics.schema.json,
schemas/depth_metrics.schema.json), computed by the same C++ code. Settings are keyword
arguments named as the CLI's flags (--delta-unit -> delta_unit); `pose_settings()` lists
them. Errors in the input raise ValueError (FileNotFoundError for a missing file) with the
CLI's one-line message; an unknown setting raises SettingError (a TypeError and a
ValueError). `idvo.store` reads training stores with h5py (torch only for SnippetDataset).
"""

from ._idvo import (  # noqa: F401  (the public API)
    SettingError,
    Trajectory,
    __version__,
    evaluate_pose,
    kitti_errors,
    pose_presets,
    pose_settings,
    read_trajectory,
    snippet_ate,
)

__all__ = [
    "SettingError",
    "Trajectory",
    "__version__",
    "depth_presets",
    "depth_settings",
    "evaluate_depth",
    "evaluate_pose",
    "kitti_errors",
    "pose_presets",
    "pose_settings",
    "read_trajectory",
    "snippet_ate",
]


def _depth():
    # OpenCV and HDF5 are loaded with the depth module, on first use only.
    from . import _idvo_depth

    return _idvo_depth


def evaluate_depth(pred, gt, preset=None, **settings):
    """Scores depth predictions as `idvo evaluate depth` does (Eigen split protocols).

    pred: an N x H x W float array (depth in metres, or disparity with disparity=True), or a
    path (.npy, .h5 with dataset depth/disparity, or a folder of KITTI depth PNGs).
    gt: a ground-truth cache written by `idvo evaluate depth --export-gt` (.h5, or .npy with
    files=LIST), or a KITTI raw root holding the test drives (files= names the list).
    preset: one of depth_presets(); settings refine it (crop="eigen", scaling="none", ...).
    Returns the CLI's JSON document as a dict, plus "per_image": arrays of each image's
    errors.
    """
    return _depth().evaluate_depth(pred, gt, preset, **settings)


def depth_presets():
    """The depth presets, name -> one-line summary."""
    return _depth().depth_presets()


def depth_settings():
    """The keyword names evaluate_depth takes besides pred, gt and preset."""
    return _depth().depth_settings()
