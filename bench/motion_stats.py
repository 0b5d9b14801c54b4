#!/usr/bin/python3
"""Vehicle-motion statistics of generated drives next to KITTI odometry ground truth.

Reads KITTI odometry-layout folders (poses/NN.txt: 12 numbers a line, row-major 3x4
world_from_cam0, camera frame x right, y down, z forward; sequences/NN/times.txt when
present, else a period of 0.1036 s) and prints, for KITTI and for the generated drives:

  * per-frame statistics: speed, longitudinal |a| (from speed differences), yaw rate (about
    the camera y axis), curvature, the share of stationary frames (speed < 0.5 m/s) and of
    stationary 5-frame windows, pitch and roll rate spread;
  * histograms of speed, |a| and |yaw rate| as text tables, each with the Wasserstein-1
    distance and the two-sample Kolmogorov-Smirnov statistic between the two samples;
  * the "mean odometry" 5-frame snippet ATE (SfMLearner protocol) of the held-out
    sequences: every step predicted as the mean step (mean translation vector, mean rotation
    vector of inv(P_i) P_{i+1}) of the training sequences.

Usage:
  motion_stats.py --kitti DIR --train GEN_DIR [--test GEN_DIR ...]
                  [--kitti-train 00,...,08] [--kitti-test 09,10]
The generated statistics pool every sequence of --train and --test; the generated ATE uses
the mean step of --train for every sequence of each --test folder.
"""

import argparse
import os
import sys

import numpy as np
from scipy import stats
from scipy.spatial.transform import Rotation

PERIOD_S = 0.1036
STOP_MPS = 0.5
WINDOW = 5


def load_poses(path):
    data = np.loadtxt(path, ndmin=2)
    poses = np.tile(np.eye(4), (len(data), 1, 1))
    poses[:, :3, :4] = data.reshape(-1, 3, 4)
    return poses


def sequences_in(folder):
    names = sorted(f[:-4] for f in os.listdir(os.path.join(folder, "poses")) if f.endswith(".txt"))
    return names


def load_sequence(folder, name):
    poses = load_poses(os.path.join(folder, "poses", name + ".txt"))
    times_path = os.path.join(folder, "sequences", name, "times.txt")
    times = np.loadtxt(times_path) if os.path.exists(times_path) else None
    if times is None or len(times) != len(poses):
        times = PERIOD_S * np.arange(len(poses))
    return poses, np.asarray(times, dtype=float)


def steps_of(poses):
    """prev_from_curr for every consecutive pair."""
    return np.linalg.inv(poses[:-1]) @ poses[1:]


def frame_stats(poses, times):
    steps = steps_of(poses)
    dt = np.diff(times)
    speed = np.linalg.norm(steps[:, :3, 3], axis=1) / dt
    rotvec = Rotation.from_matrix(steps[:, :3, :3]).as_rotvec()
    rate = np.degrees(rotvec) / dt[:, None]  # deg/s about camera x (pitch), y (yaw), z (roll)
    mid_dt = 0.5 * (dt[1:] + dt[:-1])
    accel = np.abs(np.diff(speed)) / mid_dt
    # Over 0.5 s (5 frames): less sensitive to noise in the poses than frame to frame.
    accel_05 = np.abs(speed[5:] - speed[:-5]) / (times[6:] - times[1:-5])
    moving = speed > 2.0
    curvature = np.abs(np.radians(rate[moving, 1])) / speed[moving]
    windows = np.lib.stride_tricks.sliding_window_view(speed < STOP_MPS, WINDOW - 1)
    return {
        "speed": speed,
        "accel": accel,
        "accel_05": accel_05,
        "yaw_rate": rate[:, 1],
        "pitch_rate": rate[:, 0],
        "roll_rate": rate[:, 2],
        "curvature": curvature,
        "stopped": speed < STOP_MPS,
        "stopped_windows": windows.all(axis=1),
        "any_stopped_windows": windows.any(axis=1),
    }


def pooled_stats(sequences):
    parts = [frame_stats(p, t) for p, t in sequences]
    return {k: np.concatenate([part[k] for part in parts]) for k in parts[0]}


def mean_step(sequences):
    steps = np.concatenate([steps_of(p) for p, _ in sequences])
    step = np.eye(4)
    step[:3, :3] = Rotation.from_rotvec(
        Rotation.from_matrix(steps[:, :3, :3]).as_rotvec().mean(axis=0)).as_matrix()
    step[:3, 3] = steps[:, :3, 3].mean(axis=0)
    return step


def snippet_ate(poses, step):
    """Mean over all 5-frame windows of the SfMLearner snippet ATE of a constant step."""
    pred = [np.eye(4)]
    for _ in range(WINDOW - 1):
        pred.append(pred[-1] @ step)
    pred_xyz = np.array([p[:3, 3] for p in pred])
    errors = []
    for i in range(len(poses) - WINDOW + 1):
        first_inv = np.linalg.inv(poses[i])
        gt_xyz = np.array([(first_inv @ poses[i + k])[:3, 3] for k in range(WINDOW)])
        denom = np.sum(pred_xyz * pred_xyz)
        scale = np.sum(gt_xyz * pred_xyz) / denom if denom > 0 else 0.0
        errors.append(np.sqrt(np.sum((scale * pred_xyz - gt_xyz) ** 2)) / WINDOW)
    return float(np.mean(errors))


def summary_rows(s):
    yaw = np.abs(s["yaw_rate"])
    return [
        ("frames (steps)", len(s["speed"]), "{:.0f}"),
        ("mean speed (m/s)", s["speed"].mean(), "{:.2f}"),
        ("median speed (m/s)", np.median(s["speed"]), "{:.2f}"),
        ("95th pct speed (m/s)", np.percentile(s["speed"], 95), "{:.2f}"),
        ("max speed (m/s)", s["speed"].max(), "{:.2f}"),
        ("stationary frames (%)", 100 * s["stopped"].mean(), "{:.1f}"),
        ("stationary 5-windows (%)", 100 * s["stopped_windows"].mean(), "{:.1f}"),
        ("5-windows with a stop (%)", 100 * s["any_stopped_windows"].mean(), "{:.1f}"),
        ("mean |a| (m/s^2)", s["accel"].mean(), "{:.3f}"),
        ("95th pct |a| (m/s^2)", np.percentile(s["accel"], 95), "{:.3f}"),
        ("mean |a| over 0.5 s (m/s^2)", s["accel_05"].mean(), "{:.3f}"),
        ("yaw rate sd (deg/s)", s["yaw_rate"].std(), "{:.2f}"),
        ("mean |yaw rate| (deg/s)", yaw.mean(), "{:.2f}"),
        ("95th pct |yaw rate| (deg/s)", np.percentile(yaw, 95), "{:.2f}"),
        ("frames turning > 5 deg/s (%)", 100 * (yaw > 5).mean(), "{:.1f}"),
        ("median curvature, moving (1/m)", np.median(s["curvature"]), "{:.4f}"),
        ("95th pct curvature (1/m)", np.percentile(s["curvature"], 95), "{:.4f}"),
        ("pitch rate sd (deg/s)", s["pitch_rate"].std(), "{:.3f}"),
        ("roll rate sd (deg/s)", s["roll_rate"].std(), "{:.3f}"),
    ]


def print_summary(kitti, gen):
    print("| statistic | KITTI 00-10 | generated |")
    print("|---|---:|---:|")
    for (name, a, fmt), (_, b, _) in zip(summary_rows(kitti), summary_rows(gen)):
        print(f"| {name} | {fmt.format(a)} | {fmt.format(b)} |")


def print_histogram(title, a, b, edges, unit):
    ha = np.histogram(np.clip(a, edges[0], edges[-1] - 1e-9), edges)[0] / len(a)
    hb = np.histogram(np.clip(b, edges[0], edges[-1] - 1e-9), edges)[0] / len(b)
    print(f"\n{title} ({unit})   W1 = {stats.wasserstein_distance(a, b):.3f} {unit}, "
          f"KS = {stats.ks_2samp(a, b).statistic:.3f}")
    print(f"{'bin':>14} {'KITTI %':>8} {'gen %':>8}")
    for i in range(len(edges) - 1):
        hi = f"{edges[i + 1]:g}" if i + 2 < len(edges) else "+"
        label = f"[{edges[i]:g}, {hi})"
        bar_a = "#" * int(round(40 * ha[i]))
        bar_b = "*" * int(round(40 * hb[i]))
        print(f"{label:>14} {100 * ha[i]:8.1f} {100 * hb[i]:8.1f}  {bar_a}|{bar_b}")


def distances(kitti, gen):
    out = {}
    for key, fn in (("speed", lambda s: s["speed"]), ("accel", lambda s: s["accel"]),
                    ("yaw_rate", lambda s: np.abs(s["yaw_rate"]))):
        a, b = fn(kitti), fn(gen)
        out[key] = (stats.wasserstein_distance(a, b), stats.ks_2samp(a, b).statistic)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kitti", default="/work/shared/data/kitti/odometry")
    parser.add_argument("--kitti-train", default="00,01,02,03,04,05,06,07,08")
    parser.add_argument("--kitti-test", default="09,10")
    parser.add_argument("--train", required=True, help="generated training drives (odometry layout)")
    parser.add_argument("--test", action="append", default=[],
                        help="generated held-out sequences (odometry layout); repeatable")
    args = parser.parse_args()

    k_train = [load_sequence(args.kitti, n) for n in args.kitti_train.split(",")]
    k_test_names = args.kitti_test.split(",")
    k_test = [load_sequence(args.kitti, n) for n in k_test_names]
    g_train = [load_sequence(args.train, n) for n in sequences_in(args.train)]
    g_test = [(folder, n, load_sequence(folder, n)) for folder in args.test
              for n in sequences_in(folder)]

    kitti = pooled_stats(k_train + k_test)
    gen = pooled_stats(g_train + [seq for _, _, seq in g_test])
    print(f"KITTI: {len(k_train) + len(k_test)} sequences from {args.kitti}")
    print(f"generated: {len(g_train)} training sequences from {args.train}, "
          f"{len(g_test)} held-out sequences\n")
    print_summary(kitti, gen)
    print_histogram("speed", kitti["speed"], gen["speed"],
                    [0, 0.5, 2.5, 5, 7.5, 10, 12.5, 15, 17.5, 20, 22.5, 25, 30], "m/s")
    print_histogram("|a|", kitti["accel"], gen["accel"],
                    [0, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0], "m/s^2")
    print_histogram("|yaw rate|", np.abs(kitti["yaw_rate"]), np.abs(gen["yaw_rate"]),
                    [0, 0.5, 1, 2, 3, 5, 7.5, 10, 15, 20, 30, 45], "deg/s")

    print("\nmean-odometry 5-frame snippet ATE (m), SfMLearner protocol")
    print("| data | sequence | ATE | mean speed (m/s) | stationary frames (%) |")
    print("|---|---|---:|---:|---:|")
    k_step = mean_step(k_train)
    for name, (poses, times) in zip(k_test_names, k_test):
        s = frame_stats(poses, times)
        print(f"| KITTI (mean of {args.kitti_train.split(',')[0]}-"
              f"{args.kitti_train.split(',')[-1]}) | {name} | {snippet_ate(poses, k_step):.4f} | "
              f"{s['speed'].mean():.2f} | {100 * s['stopped'].mean():.1f} |")
    g_step = mean_step(g_train)
    g_ates = []
    for folder, name, (poses, times) in g_test:
        s = frame_stats(poses, times)
        g_ates.append(snippet_ate(poses, g_step))
        print(f"| generated {folder} | {name} | {g_ates[-1]:.4f} | "
              f"{s['speed'].mean():.2f} | {100 * s['stopped'].mean():.1f} |")
    if g_test:
        # KITTI's own spread at the generated sequences' length: every test and training
        # sequence cut into chunks of that many frames (the mean step of the training set).
        length = min(len(poses) for _, _, (poses, _) in g_test)
        chunks = [snippet_ate(p[i:i + length], k_step) for p, _ in k_train + k_test
                  for i in range(0, len(p) - length + 1, length)]
        print(f"\nsnippet ATE of {length}-frame sequences: mean / median / 10th-90th pct")
        for label, values in ((f"KITTI 00-10, {len(chunks)} chunks", chunks),
                              (f"generated, {len(g_ates)} sequences", g_ates)):
            v = np.asarray(values)
            print(f"  {label}: {v.mean():.4f} / {np.median(v):.4f} / "
                  f"{np.percentile(v, 10):.4f}-{np.percentile(v, 90):.4f}")
    print(f"\nmean step |t| (m): KITTI {np.linalg.norm(k_step[:3, 3]):.3f}, "
          f"generated {np.linalg.norm(g_step[:3, 3]):.3f}")


if __name__ == "__main__":
    sys.exit(main())
