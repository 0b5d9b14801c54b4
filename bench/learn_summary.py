#!/usr/bin/env python3
"""Summary of bench/learn.sh: mean +- std over seeds of every configuration's figures.

Reads OUT_DIR/run_<config>_s<seed>/{pose_snippets.json,pose_full.json,depth.json} and the
baselines OUT_DIR/mean/pose_snippets.json, OUT_DIR/untrained/pose_snippets.json and
OUT_DIR/constant_depth.json (all written by scripts/pipeline.sh), and prints one Markdown
table per figure family with the ratios the issue names (ATE / mean odometry, abs_rel /
constant depth; the depth of the last validation too), and the predicted speed's roughness per
frame from the trajectories themselves (OUT_DIR/odo/poses for the truth). The oracles' untrained network is not
scored: --oracle-pose shows no pose, --oracle-depth no depth. Standard library only.
"""
import csv
import json
import math
import os
import re
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def mean_std(values):
    values = [v for v in values if v is not None and not math.isnan(v)]
    if not values:
        return float("nan"), float("nan")
    m = sum(values) / len(values)
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / len(values))


def fmt(pair, digits=4):
    m, s = pair
    if math.isnan(m):
        return "n/a"
    return f"{m:.{digits}f} ± {s:.{digits}f}"


def snippet_ates(path):
    return {s["name"]: s["snippet_ate"]["mean"] for s in load(path)["sequences"]}


def step_lengths(path):
    """The lengths of the steps of a KITTI 12-column trajectory (poses of the camera)."""
    positions = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) == 12:
                positions.append((v[3], v[7], v[11]))
    return [math.dist(a, b) for a, b in zip(positions, positions[1:])]


def frame_roughness(path):
    """RMS of the second difference of the step length, in per cent of the mean step: the
    roughness of the speed per frame, free of the timestamps' jitter (which gives even a
    constant step a roughness in m/s)."""
    v = step_lengths(path)
    mean = sum(v) / len(v)
    d2 = [a - 2 * b + c for a, b, c in zip(v, v[1:], v[2:])]
    return 100 * math.sqrt(sum(x * x for x in d2) / len(d2)) / mean


def last_validation(run):
    """(abs_rel, abs_rel of a constant depth) of the run's last validation row."""
    with open(os.path.join(run, "validation.csv")) as f:
        rows = list(csv.DictReader(f))
    return float(rows[-1]["abs_rel"]), float(rows[-1]["abs_rel_constant"])


def main(out):
    runs = {}
    for name in sorted(os.listdir(out)):
        m = re.fullmatch(r"run_(.+)_s(\d+)", name)
        if m and os.path.isfile(os.path.join(out, name, "pose_snippets.json")):
            runs.setdefault(m.group(1), []).append(os.path.join(out, name))
    if not runs:
        sys.exit(f"learn_summary: no finished run under {out}")
    mean = snippet_ates(os.path.join(out, "mean", "pose_snippets.json"))
    untrained = snippet_ates(os.path.join(out, "untrained", "pose_snippets.json"))
    constant = load(os.path.join(out, "constant_depth.json"))["metrics"]["abs_rel"]
    sequences = sorted(mean)

    print("\n## Pose: 5-frame snippet ATE on the held-out sequences (mean ± std over seeds)\n")
    header = "| configuration | seeds |"
    for s in sequences:
        header += f" ATE {s} | / mean odometry {s} |"
    print(header + " roughness pred (gt), m/s | per frame, % of the step |")
    print("|---|---:|" + "---:|---:|" * len(sequences) + "---:|---:|")
    gt_rough = [frame_roughness(os.path.join(out, "odo", "poses", f"{s}.txt")) for s in sequences]
    mean_rough = [frame_roughness(os.path.join(out, "mean", "pred", f"{s}.txt")) for s in sequences]
    print("| mean odometry | |" + "".join(f" {mean[s]:.4f} | 1 |" for s in sequences) +
          f" | {fmt(mean_std(mean_rough), 2)} (truth {fmt(mean_std(gt_rough), 2)}) |")
    print("| untrained network | |" +
          "".join(f" {untrained[s]:.4f} | {untrained[s] / mean[s]:.2f} |" for s in sequences) +
          " | |")
    for config, dirs in runs.items():
        row = f"| {config} | {len(dirs)} |"
        if config == "oracle-pose":  # its pose network never learnt: the losses had the truth
            print(row + " (true poses) | |" * len(sequences) + " | |")
            continue
        for s in sequences:
            ates = [snippet_ates(os.path.join(d, "pose_snippets.json"))[s] for d in dirs]
            row += f" {fmt(mean_std(ates))} | {fmt(mean_std([a / mean[s] for a in ates]), 2)} |"
        rough, rough_gt = [], []
        for d in dirs:
            for seq in load(os.path.join(d, "pose_full.json"))["sequences"]:
                sm = seq.get("smoothness", {})
                rough.append(sm.get("roughness_pred_mps"))
                rough_gt.append(sm.get("roughness_gt_mps"))
        frame = [frame_roughness(os.path.join(d, "pred", f"{s}.txt")) for d in dirs
                 for s in sequences]
        print(row + f" {fmt(mean_std(rough), 3)} ({fmt(mean_std(rough_gt), 3)}) | "
              f"{fmt(mean_std(frame), 2)} |")

    print("\n## Depth: generated Eigen test images (median scaling, Garg crop, 80 m) at "
          "best_depth.pt (chosen on the validation depth; best.pt where a run has none) and at "
          "best.pt (the pose's choice), and the validation at the last iteration (held-out shots "
          "of the store, dense truth)\n")
    print("| configuration | seeds | abs_rel | / constant depth | a1 | at best.pt / constant | "
          "validation abs_rel | / constant |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| constant depth | | {constant:.4f} | 1 | | | | |")
    for config, dirs in runs.items():
        if config == "oracle-depth":  # its depth network never learnt: the losses had the truth
            print(f"| {config} | {len(dirs)} | (true depth) | | | | | |")
            continue
        metrics = [load(os.path.join(d, "depth.json"))["metrics"] for d in dirs]
        abs_rel = [m["abs_rel"] for m in metrics]
        # Runs without a separate depth checkpoint read their depth from best.pt.
        at_pose = []
        for d, a in zip(dirs, abs_rel):
            p = os.path.join(d, "depth_at_pose_best.json")
            at_pose.append(load(p)["metrics"]["abs_rel"] if os.path.exists(p) else a)
        last = [last_validation(d) for d in dirs]
        print(f"| {config} | {len(dirs)} | {fmt(mean_std(abs_rel))} | "
              f"{fmt(mean_std([a / constant for a in abs_rel]), 2)} | "
              f"{fmt(mean_std([m['a1'] for m in metrics]), 3)} | "
              f"{fmt(mean_std([a / constant for a in at_pose]), 2)} | "
              f"{fmt(mean_std([v[0] for v in last]))} | "
              f"{fmt(mean_std([v[0] / v[1] for v in last]), 2)} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/bench-learn")
