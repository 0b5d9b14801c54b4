#!/usr/bin/env python3
"""SIGKILL at seeded random moments during every idvo command that writes files.

For each command the script first runs it once uninterrupted (the reference, and its time),
then KILLS times: starts it, sends SIGKILL after a random share of the reference time, and
checks what the killed run left:
  * each output path either does not exist or is complete (equal to the reference's files,
    or for a store: `idvo inspect` accepts it); nothing else appears but hidden temporaries;
  * the next run (the same command with --force, or `train --resume` when the run folder
    exists) succeeds, removes the killed run's temporaries, and for train continues with
    losses bit-identical to the uninterrupted run's.
Prints a table (command, kills, outputs absent / complete after the kill, failures) and exits
non-zero on any failure.

With --disk-full (needs root, to mount small tmpfs folders) every command also writes its
outputs into a file system with a share of their size free (--fractions), and into a read-only
one: it must fail with one line "idvo: error: ..." and exit 1 (or succeed, when they fit),
leave no output that is not complete and no temporary file, and leave its inputs untouched.

Usage: faults.py [--kills N] [--seed S] [--build DIR] [--only CMDS] [--disk-full] [--keep]
"""

import argparse
import filecmp
import hashlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def run(cmd, cwd, check=True):
    r = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if check and r.returncode != 0:
        raise SystemExit(f"faults: setup failed: {' '.join(cmd)}\n{r.stderr}")
    return r


def tree_digest(path):
    """A digest of a file or folder: names and bytes of every file, hidden ones excluded."""
    h = hashlib.sha256()
    if os.path.isfile(path):
        with open(path, "rb") as f:
            h.update(f.read())
        return h.hexdigest()
    for root, dirs, files in os.walk(path):
        dirs.sort()
        for name in sorted(files):
            full = os.path.join(root, name)
            h.update(os.path.relpath(full, path).encode())
            with open(full, "rb") as f:
                h.update(f.read())
    return h.hexdigest()


def temporaries(folder):
    return sorted(n for n in os.listdir(folder) if ".tmp-" in n)


def loss_rows(run_dir):
    """log.csv's loss columns (all but elapsed time and rate), as text: compared exactly."""
    with open(os.path.join(run_dir, "log.csv")) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    keep = [i for i, n in enumerate(header) if n not in ("elapsed_s", "iterations_per_s")]
    return [",".join(line.split(",")[i] for i in keep) for line in lines[1:]]


class Command:
    """One command: its argument list, the outputs it writes, and how to judge them."""

    def __init__(self, name, args, outputs, compare="digest"):
        self.name, self.args, self.outputs, self.compare = name, args, outputs, compare
        self.reference = {}
        self.seconds = 0.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=20, help="kills per command")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--build", default=os.path.join(os.path.dirname(__file__), "..", "build"))
    parser.add_argument("--only", default="", help="comma-separated command names")
    parser.add_argument("--keep", action="store_true", help="keep the scratch folder")
    parser.add_argument("--disk-full", action="store_true",
                        help="also a full disk and a read-only folder (root: tmpfs mounts)")
    parser.add_argument("--fractions", default="0.02,0.3,0.7,1.5",
                        help="free space as shares of the outputs' size, for --disk-full")
    a = parser.parse_args()
    idvo = os.path.abspath(os.path.join(a.build, "cli", "idvo"))
    if not os.access(idvo, os.X_OK):
        raise SystemExit(f"faults: {idvo} not built")
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="idvo-faults-")
    try:
        return campaign(idvo, work, a, rng)
    finally:
        if a.keep:
            print(f"faults: scratch folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


def setup(idvo, work):
    """The inputs of the commands under test: tiny generated drives, a store, a trained run."""
    q = [idvo, "-q"]
    run(q + ["synth", "--out", "raw", "--drives", "2", "--test-drives", "1", "--frames", "16",
             "--width", "416", "--height", "128", "--sensors", "cam2,cam3,velodyne,depth",
             "--test-frames", "3", "--seed", "3"], work)
    run(q + ["synth", "--out", "odo", "--layout", "odometry", "--drives", "1", "--frames", "30",
             "--width", "416", "--height", "128", "--sensors", "cam2", "--seed", "4"], work)
    run(q + ["prepare", "--raw", "raw", "--out", "train.h5", "--width", "208", "--height", "64",
             "--window", "5"], work)
    run(q + ["train", "--store", "train.h5", "--run", "base", "--size", "tiny", "--batch", "2",
             "--iterations", "2", "--validate-every", "0", "--threads", "1"], work)
    run(q + ["infer", "pose", "--checkpoint", "base/checkpoints/last.pt", "--odometry", "odo",
             "--sequences", "00", "--out", "pred"], work)
    run(q + ["infer", "depth", "--checkpoint", "base/checkpoints/last.pt", "--data", "raw",
             "--files", "raw/test_files_eigen.txt", "--out", "depth.npy"], work)
    run(q + ["evaluate", "pose", "--gt", "odo/poses/00.txt", "--pred", "pred/00.txt",
             "--json", "pose.json", "--csv-dir", "pose_csv"], work)
    run(q + ["evaluate", "depth", "--data", "raw", "--pred", "depth.npy", "--json", "depth.json",
             "--csv", "depth.csv"], work)


def commands(idvo):
    train_args = ["train", "--store", "train.h5", "--run", "run", "--size", "tiny", "--batch", "2",
                  "--iterations", "8", "--checkpoint-every", "2", "--validate-every", "4",
                  "--val-windows", "2", "--threads", "1", "--seed", "5"]
    return [
        Command("synth", ["synth", "--out", "out_synth", "--drives", "1", "--frames", "12",
                          "--width", "416", "--height", "128", "--sensors", "cam2,velodyne",
                          "--seed", "6"], ["out_synth"]),
        Command("prepare", ["prepare", "--raw", "raw", "--out", "out.h5", "--width", "208",
                            "--height", "64", "--window", "5"], ["out.h5"], compare="inspect"),
        Command("train", train_args, ["run"], compare="train"),
        Command("infer pose", ["infer", "pose", "--checkpoint", "base/checkpoints/last.pt",
                               "--odometry", "odo", "--sequences", "00", "--out", "out_pred"],
                ["out_pred"]),
        Command("infer depth", ["infer", "depth", "--checkpoint", "base/checkpoints/last.pt",
                                "--data", "raw", "--files", "raw/test_files_eigen.txt", "--out",
                                "out_depth.npy"], ["out_depth.npy"]),
        Command("evaluate pose", ["evaluate", "pose", "--gt", "odo/poses/00.txt", "--pred",
                                  "pred/00.txt", "--json", "out_pose.json", "--csv-dir",
                                  "out_pose_csv", "--report", "out_pose.html"],
                ["out_pose.json", "out_pose_csv", "out_pose.html"]),
        Command("evaluate depth", ["evaluate", "depth", "--data", "raw", "--pred", "depth.npy",
                                   "--json", "out_depth.json", "--csv", "out_depth.csv"],
                ["out_depth.json", "out_depth.csv"]),
        Command("evaluate batch", ["evaluate", "batch", "--gt", "odo/poses/{seq}.txt",
                                   "--sequences", "00", "--method", "a=pred/{seq}.txt",
                                   "--markdown", "out_table.md", "--csv", "out_table.csv",
                                   "--json", "out_table.json"],
                ["out_table.md", "out_table.csv", "out_table.json"]),
        Command("report", ["report", "--pose", "a=pose.json", "--depth", "a=depth.json",
                           "--run", "a=base", "-o", "out_report.html"], ["out_report.html"]),
    ]


def judge(cmd, idvo, work):
    """What a killed (or finished) run left: 'absent', 'complete', or a failure message."""
    states = []
    for out in cmd.outputs:
        path = os.path.join(work, out)
        if not os.path.exists(path):
            states.append("absent")
            continue
        if cmd.compare == "inspect":
            r = run([idvo, "-q", "inspect", path], work, check=False)
            if r.returncode != 0:
                return f"{out} exists but inspect refuses it: {r.stderr.strip()}"
        elif cmd.compare == "train":
            if not os.path.exists(os.path.join(path, "checkpoints", "last.pt")):
                return f"{out} exists without checkpoints/last.pt"
        elif cmd.compare == "exists":
            pass
        elif tree_digest(path) != cmd.reference[out]:
            return f"{out} exists but differs from the uninterrupted run's"
        states.append("complete")
    return states


def rerun(cmd, idvo, work):
    """The next run after a kill: --resume for a run folder, else the command with --force."""
    if cmd.compare == "train" and os.path.exists(os.path.join(work, "run")):
        return run([idvo, "-q"] + cmd.args + ["--resume"], work, check=False)
    return run([idvo, "-q"] + cmd.args + ["--force"], work, check=False)


def size_of(path):
    if os.path.isfile(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(path) for f in fs)


def input_digests(work, outputs):
    """Digests of every file in the scratch folder that is not an output: the inputs."""
    digests = {}
    for root, dirs, files in os.walk(work):
        rel = os.path.relpath(root, work)
        top = rel.split(os.sep)[0]
        if top in outputs or top == "full" or any(n.startswith(".") for n in rel.split(os.sep)):
            dirs[:] = []
            continue
        for f in files:
            if f not in outputs:
                digests[os.path.join(rel, f)] = tree_digest(os.path.join(root, f))
    return digests


def disk_full(cmd, idvo, work, fractions, table):
    """The command with its outputs on a file system that cannot hold them, then a read-only one."""
    if os.geteuid() != 0:
        table.append((cmd.name, "-", "skipped (needs root for tmpfs mounts)"))
        return []
    need = sum(size_of(os.path.join(work, out)) for out in cmd.outputs)
    mount = os.path.join(work, "full")
    args = [("full/" + x if x in cmd.outputs else x) for x in cmd.args]
    if cmd.compare == "train":
        need *= 2  # a checkpoint is written beside the one it replaces
    failures = []
    before = input_digests(work, cmd.outputs)
    for fraction in fractions + ["read-only"]:
        os.makedirs(mount, exist_ok=True)
        read_only = fraction == "read-only"
        size = 4096 * (int(need * (1 if read_only else fraction)) // 4096 + 64)
        options = f"size={size}" + (",ro" if read_only else "")
        if subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", mount]).returncode != 0:
            table.append((cmd.name, str(fraction), "skipped (mount refused)"))
            return failures
        try:
            if not read_only:
                # Leave `fraction` of the outputs' size free: fill the rest.
                free = os.statvfs(mount).f_bavail * os.statvfs(mount).f_frsize
                with open(os.path.join(mount, ".filler"), "wb") as f:
                    f.write(b"\0" * max(0, free - int(need * fraction)))
            r = run([idvo, "-q"] + args, work, check=False)
            label = "read-only" if read_only else f"{fraction:g} x {need} B"
            lines = r.stderr.strip().splitlines()
            if r.returncode == 0:
                state = judge(Command(cmd.name, args, ["full/" + o for o in cmd.outputs],
                                      "inspect" if cmd.compare == "inspect" else "exists"),
                              idvo, work)
                outcome = "succeeded (the outputs fit)"
                if isinstance(state, str) or "absent" in state:
                    failures.append(f"{cmd.name}: {label}: exit 0 but outputs {state}")
            else:
                outcome = f"exit {r.returncode}: {lines[-1] if lines else '(no message)'}"
                if r.returncode != 1 or len(lines) != 1 or not lines[0].startswith("idvo: error: "):
                    failures.append(f"{cmd.name}: {label}: not one error line with exit 1: "
                                    f"exit {r.returncode}, {lines[-3:]}")
                left = [o for o in cmd.outputs if os.path.exists(os.path.join(mount, o))]
                if left and cmd.compare != "train":
                    failures.append(f"{cmd.name}: {label}: failed but left {left}")
                if cmd.compare == "train" and left and not os.path.exists(
                        os.path.join(mount, "run", "checkpoints", "last.pt")):
                    failures.append(f"{cmd.name}: {label}: left a run folder without last.pt")
            stray = [n for n in temporaries(mount)]
            if stray:
                failures.append(f"{cmd.name}: {label}: temporaries left: {stray}")
            table.append((cmd.name, label, outcome[:160]))
        finally:
            subprocess.run(["umount", mount])
    if input_digests(work, cmd.outputs) != before:
        failures.append(f"{cmd.name}: an input changed while its outputs could not be written")
    return failures


def campaign(idvo, work, a, rng):
    t0 = time.time()
    setup(idvo, work)
    print(f"faults: inputs generated in {time.time() - t0:.1f} s ({work})")
    only = set(filter(None, a.only.split(",")))
    rows, failures, disk_rows = [], [], []
    for cmd in commands(idvo):
        if only and cmd.name not in only:
            continue
        start = time.time()
        run([idvo, "-q"] + cmd.args, work)
        cmd.seconds = time.time() - start
        for out in cmd.outputs:
            cmd.reference[out] = tree_digest(os.path.join(work, out))
        reference_losses = loss_rows(os.path.join(work, "run")) if cmd.compare == "train" else None
        absent = complete = 0
        cmd_failures = []
        for k in range(a.kills):
            for out in cmd.outputs:
                p = os.path.join(work, out)
                if os.path.isdir(p):
                    shutil.rmtree(p)
                elif os.path.exists(p):
                    os.remove(p)
            # Kill moments from the very start to past the end of the reference time; a tenth
            # land in the first 5 % (start-up, the first files).
            share = rng.uniform(0.0, 0.05) if rng.random() < 0.1 else rng.uniform(0.0, 1.1)
            proc = subprocess.Popen([idvo, "-q"] + cmd.args, cwd=work,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(share * cmd.seconds)
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            state = judge(cmd, idvo, work)
            if isinstance(state, str):
                cmd_failures.append(f"kill {k} at {share:.2f}: {state}")
                continue
            absent += state.count("absent")
            complete += state.count("complete")
            r = rerun(cmd, idvo, work)
            if r.returncode != 0:
                cmd_failures.append(f"kill {k} at {share:.2f}: the next run failed: "
                                    f"{r.stderr.strip().splitlines()[-1:]}")
                continue
            left = temporaries(work)
            if left:
                cmd_failures.append(f"kill {k}: temporaries left after the next run: {left}")
            state = judge(cmd, idvo, work)
            if isinstance(state, str) or "absent" in state:
                cmd_failures.append(f"kill {k}: after the next run: {state}")
            if cmd.compare == "train" and loss_rows(os.path.join(work, "run")) != reference_losses:
                cmd_failures.append(f"kill {k} at {share:.2f}: resumed losses differ from the "
                                    "uninterrupted run's")
        rows.append((cmd.name, a.kills, cmd.seconds, absent, complete, len(cmd_failures)))
        failures += [f"{cmd.name}: {f}" for f in cmd_failures]
        print(f"faults: {cmd.name}: {a.kills} kills, {len(cmd_failures)} failures", flush=True)
        if a.disk_full:
            failures += disk_full(cmd, idvo, work, [float(f) for f in a.fractions.split(",")],
                                  disk_rows)
    print("\n| command | kills | run time (s) | outputs absent after a kill | outputs complete "
          "after a kill | failures |\n|---|---:|---:|---:|---:|---:|")
    for name, kills, seconds, absent, complete, failed in rows:
        print(f"| {name} | {kills} | {seconds:.2f} | {absent} | {complete} | {failed} |")
    if disk_rows:
        print("\n| command | free space | outcome |\n|---|---|---|")
        for name, free, outcome in disk_rows:
            print(f"| {name} | {free} | {outcome} |")
    for f in failures:
        print("FAIL " + f)
    print(f"\nfaults: {'FAILED' if failures else 'passed'} in {time.time() - t0:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
