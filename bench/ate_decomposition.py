#!/usr/bin/python3
"""What a pose network must get right to beat mean odometry on the 5-frame snippet ATE.

Replays a sequence with the mean-odometry step (the constant motion `idvo infer mean-odometry`
writes) and with one component of it replaced by the truth (yaw, lateral translation, ...) or
zeroed (the direction of travel "straight ahead" in the camera), and prints the snippet ATE of
each (SfMLearner's protocol: 5-frame windows in their first frame, one least-squares scale,
sqrt(sum |e|^2) / 5, mean over windows). The ATE is recomputed here in numpy; the first row
equals `idvo evaluate pose` on the same files.

Usage: bench/ate_decomposition.py GT_POSES.txt MEAN_ODOMETRY_PRED.txt
  (KITTI 12-column files, e.g. build/demo/odo/poses/00.txt build/demo/mean/pred/00.txt)
"""
import sys

import numpy as np
from scipy.spatial.transform import Rotation


def load(path):
    rows = np.loadtxt(path, ndmin=2)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def snippet_ate(gt, pred, window=5):
    errors = []
    for i in range(len(gt) - window + 1):
        g = np.linalg.inv(gt[i]) @ gt[i:i + window]
        p = np.linalg.inv(pred[i]) @ pred[i:i + window]
        gp = g[:, :3, 3] - g[0, :3, 3]
        pp = p[:, :3, 3] - p[0, :3, 3]
        scale = np.sum(gp * pp) / max(np.sum(pp * pp), 1e-12)
        errors.append(np.sqrt(np.sum((scale * pp - gp) ** 2)) / window)
    return float(np.mean(errors))


def to_vector(step):  # tx ty tz, rotation vector (x: pitch, y: yaw, z: roll in the camera)
    return np.r_[step[:3, 3], Rotation.from_matrix(step[:3, :3]).as_rotvec()]


def to_matrix(v):
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(v[3:]).as_matrix()
    m[:3, 3] = v[:3]
    return m


def replay(vectors):
    poses = [np.eye(4)]
    for v in vectors:
        poses.append(poses[-1] @ to_matrix(v))
    return np.array(poses)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    gt = load(sys.argv[1])
    mean_pred = load(sys.argv[2])
    mean = to_vector(np.linalg.inv(mean_pred[0]) @ mean_pred[1])
    truth = np.array([to_vector(np.linalg.inv(gt[i]) @ gt[i + 1]) for i in range(len(gt) - 1)])
    tx, ty, yaw = 0, 1, 4

    def with_(**parts):
        out = np.tile(mean, (len(truth), 1))
        for name, value in parts.items():
            j = {"tx": tx, "ty": ty, "yaw": yaw}[name]
            out[:, j] = value
        return out

    rows = [
        ("mean odometry", with_()),
        ("  with ty = 0 (travel straight ahead in the camera)", with_(ty=0.0)),
        ("  with tx = 0", with_(tx=0.0)),
        ("  with the true yaw", with_(yaw=truth[:, yaw])),
        ("  with 0.5 x the true yaw", with_(yaw=0.5 * truth[:, yaw])),
        ("  with 0.25 x the true yaw", with_(yaw=0.25 * truth[:, yaw])),
        ("  with the true yaw and tx", with_(yaw=truth[:, yaw], tx=truth[:, tx])),
    ]
    moving = truth[:, 2] > 0.3 * np.abs(truth[:, 2]).max()
    print(f"# {sys.argv[1]}: {len(gt)} poses; mean step ty/tz {mean[ty] / mean[2]:.4f} "
          f"(truth over moving steps {truth[moving, ty].mean() / truth[moving, 2].mean():.4f})")
    for name, vectors in rows:
        print(f"{name:55s} {snippet_ate(gt, replay(vectors)):.4f}")


if __name__ == "__main__":
    main()
