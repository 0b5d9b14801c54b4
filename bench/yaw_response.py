#!/usr/bin/python3
"""How a pose network's yaw follows the truth: gain, correlation, lag and the turns' onsets.

Compares the per-frame yaw of a predicted trajectory (KITTI 12-column, e.g. the full pass of
`idvo infer pose`) with the ground truth's, and prints per sequence:
- slope and correlation of the predicted yaw on the true one (1 and 1 for a perfect network);
- the lag (frames) at which the correlation of prediction[t + lag] with truth[t] peaks
  (0: the network answers at once; > 0: it follows the images late);
- over the frames of sharp turns (|true yaw| > SHARP rad per frame), the mean predicted share
  of the true yaw, and the number of frames from each turn's onset (the truth first above
  SHARP) until the prediction first reaches half of the truth.
Numpy only; the yaw is the rotation about the camera's y axis (KITTI: x right, y down, z
forward).

Usage: bench/yaw_response.py GT_DIR PRED_DIR [SEQUENCES] [SHARP]
  e.g. bench/yaw_response.py build/demo/odo/poses build/demo/run/pred 00,01 0.02
"""
import sys

import numpy as np


def load(path):
    rows = np.loadtxt(path, ndmin=2)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def yaw_steps(poses):
    steps = np.linalg.inv(poses[:-1]) @ poses[1:]
    return np.arctan2(steps[:, 0, 2], steps[:, 2, 2])


def lagged_correlation(pred, truth, lag):
    a = pred[lag:] if lag >= 0 else pred[:lag]
    b = truth[: len(truth) - lag] if lag >= 0 else truth[-lag:]
    return float(np.corrcoef(a, b)[0, 1])


def onset_delays(pred, truth, sharp):
    """Frames from each sharp turn's onset until the prediction reaches half the truth."""
    delays = []
    t = 0
    while t < len(truth):
        if abs(truth[t]) > sharp and (t == 0 or abs(truth[t - 1]) <= sharp):
            sign = np.sign(truth[t])
            d = 0
            while t + d < len(truth) and sign * pred[t + d] < 0.5 * abs(truth[t + d]):
                d += 1
                if abs(truth[min(t + d, len(truth) - 1)]) <= sharp:
                    break
            delays.append(d)
        t += 1
    return delays


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    gt_dir, pred_dir = argv[1], argv[2]
    sequences = argv[3].split(",") if len(argv) > 3 else ["00", "01"]
    sharp = float(argv[4]) if len(argv) > 4 else 0.02
    print("| sequence | slope | correlation | best lag (correlation) | sharp-turn frames | "
          "predicted share there | onset delays (frames) |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for seq in sequences:
        truth = yaw_steps(load(f"{gt_dir}/{seq}.txt"))
        pred = yaw_steps(load(f"{pred_dir}/{seq}.txt"))
        if len(truth) != len(pred):
            sys.stderr.write(f"{pred_dir}/{seq}.txt: {len(pred) + 1} poses, the truth "
                             f"{len(truth) + 1}\n")
            return 1
        slope = float(np.polyfit(truth, pred, 1)[0])
        corr = float(np.corrcoef(truth, pred)[0, 1])
        lags = list(range(0, 16))
        corrs = [lagged_correlation(pred, truth, lag) for lag in lags]
        best = int(np.argmax(corrs))
        turning = np.abs(truth) > sharp
        share = (float(np.mean(pred[turning] * np.sign(truth[turning]) / np.abs(truth[turning])))
                 if turning.any() else float("nan"))
        delays = onset_delays(pred, truth, sharp)
        print(f"| {seq} | {slope:.2f} | {corr:.2f} | {lags[best]} ({corrs[best]:.2f}) | "
              f"{int(turning.sum())} | {share:.2f} | {', '.join(map(str, delays)) or '-'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
