#!/usr/bin/env python3
"""The Eigen-split depth protocol in NumPy: the peer of `idvo evaluate depth --gt-cache`.

    depth_numpy.py GT_CACHE PRED_NPY [--sparse]

Reads the sparse ground truth written by `idvo evaluate depth --export-gt` (h5py) and an
N x H x W float32 .npy of depth predictions, and scores them as SfMLearner's / monodepth2's
evaluation does (protocols.md §3): each prediction resized bilinearly to its ground truth's size
(OpenCV's INTER_LINEAR arithmetic, half-pixel centres, clamped at the borders, float32), the Garg
crop, 0.001 < gt < 80 m, per-image median scaling, the prediction clamped to the caps, the seven
errors of compute_errors, mean over images. Default: the whole image is resized, as the
published loops do (cv2.resize, then the mask); --sparse samples the bilinear prediction at the
ground-truth pixels only (the fastest NumPy form). Prints one JSON line: the mean errors, the
pixel count and the seconds of reading and of scoring. NumPy and h5py only.
"""
import json
import sys
import time

import h5py
import numpy as np


def resize_axes(size_in, size_out):
    """OpenCV's INTER_LINEAR source index and float32 weight of every output position."""
    scale = size_in / size_out
    f = ((np.arange(size_out) + 0.5) * scale - 0.5).astype(np.float32)
    i0 = np.floor(f).astype(np.int64)
    a = (f - i0).astype(np.float32)
    low = i0 < 0
    i0[low], a[low] = 0, 0
    high = i0 >= size_in - 1
    i0[high], a[high] = size_in - 1, 0
    i1 = np.minimum(i0 + 1, size_in - 1)
    return i0, i1, a


def resize(pred, height, width):
    """cv2.resize(pred, (width, height), interpolation=cv2.INTER_LINEAR) for float32."""
    x0, x1, ax = resize_axes(pred.shape[1], width)
    y0, y1, ay = resize_axes(pred.shape[0], height)
    rows = pred[:, x0] * (1 - ax) + pred[:, x1] * ax
    return rows[y0] * (1 - ay)[:, None] + rows[y1] * ay[:, None]


def sample(pred, height, width, rows, cols):
    """The same bilinear values at the pixels (rows, cols) only."""
    x0, x1, ax = resize_axes(pred.shape[1], width)
    y0, y1, ay = resize_axes(pred.shape[0], height)
    a, b = ax[cols], ay[rows]
    top = pred[y0[rows], x0[cols]] * (1 - a) + pred[y0[rows], x1[cols]] * a
    bottom = pred[y1[rows], x0[cols]] * (1 - a) + pred[y1[rows], x1[cols]] * a
    return top * (1 - b) + bottom * b


def garg_mask(height, width):
    return (int(0.40810811 * height), int(0.99189189 * height),
            int(0.03594771 * width), int(0.96405229 * width))


def compute_errors(gt, pred):
    thresh = np.maximum(gt / pred, pred / gt)
    a1 = (thresh < 1.25).mean()
    a2 = (thresh < 1.25 ** 2).mean()
    a3 = (thresh < 1.25 ** 3).mean()
    rmse = np.sqrt(((gt - pred) ** 2).mean())
    rmse_log = np.sqrt(((np.log(gt) - np.log(pred)) ** 2).mean())
    abs_rel = np.mean(np.abs(gt - pred) / gt)
    sq_rel = np.mean(((gt - pred) ** 2) / gt)
    return abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3


def main(gt_path, pred_path, sparse):
    t0 = time.perf_counter()
    with h5py.File(gt_path, "r") as f:
        missing = json.loads(f.attrs["missing"])
        sizes = f["sizes"][()]
        offsets = f["offsets"][()]
        pixels = f["pixels"][()]
        values = f["values"][()]
    preds = np.load(pred_path)
    t1 = time.perf_counter()
    errors, count = [], 0
    min_depth, max_depth = 1e-3, 80.0
    for i in range(len(missing)):
        if missing[i]:
            continue
        height, width = int(sizes[i, 0]), int(sizes[i, 1])
        index = pixels[offsets[i]:offsets[i + 1]]
        depth = values[offsets[i]:offsets[i + 1]].astype(np.float64)
        rows, cols = index // width, index % width
        r0, r1, c0, c1 = garg_mask(height, width)
        keep = ((rows >= r0) & (rows < r1) & (cols >= c0) & (cols < c1) &
                (depth > min_depth) & (depth < max_depth))
        if not keep.any():
            continue
        rows, cols, gt = rows[keep], cols[keep], depth[keep]
        if sparse:
            pred = sample(preds[i], height, width, rows, cols)
        else:
            pred = resize(preds[i], height, width)[rows, cols]
        pred *= np.median(gt) / np.median(pred)  # as the published code: in place, float32
        pred[pred < min_depth] = min_depth
        pred[pred > max_depth] = max_depth
        errors.append(compute_errors(gt, pred))
        count += len(gt)
    mean = np.array(errors).mean(0)
    t2 = time.perf_counter()
    names = ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"]
    out = {k: float(v) for k, v in zip(names, mean)}
    out.update(pixels=count, images=len(errors), seconds_read=t1 - t0, seconds_score=t2 - t1)
    print(json.dumps(out))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], "--sparse" in sys.argv[3:])
