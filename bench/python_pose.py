"""idvo.evaluate_pose against evo's core library on the same arrays, in one process and run.

    python3 bench/python_pose.py EVO_SOURCE GT.txt EST.txt [TIMES.txt]

EVO_SOURCE is a folder holding evo's package (evo/), fetched outside the repository (see
bench/python_pose.sh). Both sides get the same N x 4 x 4 arrays, already in memory:
- idvo: one evaluate_pose call, all five metric families (snippet ATE, APE Sim(3) with the
  unaligned APE beside it, RPE, KITTI t_rel/r_rel, velocity smoothness);
- evo: APE with no alignment, SE(3) and Sim(3) (Umeyama), and RPE over 1 frame and 100 m,
  through evo.core (trajectory.PosePath3D, metrics.APE / RPE), each with all its statistics.
Then both again from the files (idvo.evaluate_pose on the paths, evo's file_interface).
Each side runs `--repeats` times, interleaved; the medians and their ratio are printed.
"""

import argparse
import copy
import statistics
import sys
import time

import numpy as np


def square(rows):
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("evo_source")
    parser.add_argument("gt")
    parser.add_argument("est")
    parser.add_argument("times", nargs="?")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()

    sys.path.insert(0, args.evo_source)
    from evo.core import metrics, trajectory
    from evo.core.units import Unit
    from evo.tools import file_interface

    import idvo

    gt, est = square(np.loadtxt(args.gt)), square(np.loadtxt(args.est))
    times = np.loadtxt(args.times) if args.times else None

    def run_idvo():
        return idvo.evaluate_pose(idvo.Trajectory(gt), idvo.Trajectory(est), times=times)

    def run_idvo_files():
        return idvo.evaluate_pose(args.gt, args.est, times=args.times)

    def run_evo_files():
        ref = file_interface.read_kitti_poses_file(args.gt)
        est_file = file_interface.read_kitti_poses_file(args.est)
        return run_evo(ref, est_file.poses_se3)

    def run_evo(ref=None, est_poses=None):
        ref = ref or trajectory.PosePath3D(poses_se3=list(gt))
        est_poses = est if est_poses is None else est_poses
        out = {}
        for name, align, scale in (("none", False, False), ("se3", True, False),
                                   ("sim3", True, True)):
            e = trajectory.PosePath3D(poses_se3=list(est_poses))
            if align:
                e.align(ref, correct_scale=scale)
            ape = metrics.APE(metrics.PoseRelation.translation_part)
            ape.process_data((ref, e))
            out["ape_" + name] = ape.get_all_statistics()
        aligned = trajectory.PosePath3D(poses_se3=list(est_poses))
        aligned.align(ref, correct_scale=True)
        for name, delta, unit in (("1f", 1, Unit.frames), ("100m", 100, Unit.meters)):
            rpe = metrics.RPE(metrics.PoseRelation.translation_part, delta=delta,
                              delta_unit=unit, all_pairs=False)
            rpe.process_data((ref, copy.deepcopy(aligned)))
            out["rpe_" + name] = rpe.get_all_statistics()
        return out

    ours, theirs, ours_files, theirs_files = [], [], [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        r = run_idvo()
        t1 = time.perf_counter()
        e = run_evo()
        t2 = time.perf_counter()
        run_idvo_files()
        t3 = time.perf_counter()
        run_evo_files()
        t4 = time.perf_counter()
        ours.append(t1 - t0)
        theirs.append(t2 - t1)
        ours_files.append(t3 - t2)
        theirs_files.append(t4 - t3)

    # The two agree where they compute the same thing (evo's Sim(3) APE, its RPE over 1 frame).
    ape_diff = abs(r["ape"]["translation_m"]["rmse"] - e["ape_sim3"]["rmse"])
    a, b = statistics.median(ours), statistics.median(theirs)
    print(f"poses: {len(gt)}")
    print(f"idvo.evaluate_pose (5 families): median {a * 1e3:.1f} ms over {args.repeats}")
    print(f"evo.core APE none/SE3/Sim3 + RPE 1 frame/100 m: median {b * 1e3:.1f} ms")
    print(f"ratio evo / idvo: {b / a:.1f}x")
    fa, fb = statistics.median(ours_files), statistics.median(theirs_files)
    print(f"from the files: idvo {fa * 1e3:.1f} ms, evo (file_interface + the same) "
          f"{fb * 1e3:.1f} ms, ratio {fb / fa:.1f}x")
    print(f"APE Sim(3) RMSE idvo {r['ape']['translation_m']['rmse']:.9f} m, "
          f"evo {e['ape_sim3']['rmse']:.9f} m (|diff| {ape_diff:.1e})")


if __name__ == "__main__":
    main()
