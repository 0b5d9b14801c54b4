"""The README's notebook example: ORB-SLAM2 on KITTI 00, scored as the devkit, evo and SfMLearner do.

    python3 python/examples/kitti_00.py [SHARED_DATA]
"""
import sys

import idvo

data = sys.argv[1] if len(sys.argv) > 1 else "../shared/data"
gt, est = f"{data}/kitti/odometry/poses/00.txt", f"{data}/trajectories/kitti_00/KITTI_00_ORB.txt"
r = idvo.evaluate_pose(gt, est)  # every family: snippet ATE, APE, RPE, KITTI, smoothness
print(f"t_rel {r['kitti']['t_rel_pct']:.4f} %  r_rel {r['kitti']['r_rel_deg_per_100m']:.4f} deg/100m")
print(f"APE Sim(3) RMSE {r['ape']['translation_m']['rmse']:.4f} m  ATE-5 {r['snippet_ate']['mean']:.6f} m")
