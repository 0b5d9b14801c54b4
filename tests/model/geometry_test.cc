#include "dataset/sampler.h"
#include "model/dhem.h"
#include "model/icp.h"
#include "model/warp.h"
#include "synth/motion.h"
#include "synth/render.h"
#include "synth/rig.h"
#include "synth/world.h"
#include "tests/test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace idvo::model {
namespace {

torch::Tensor ToTensor(const Eigen::Matrix4d& m) {
  torch::Tensor t = torch::empty({1, 4, 4}, torch::kDouble);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t[0][r][c] = m(r, c);
  return t;
}

torch::Tensor ToTensor(const Eigen::Matrix3d& m) {
  torch::Tensor t = torch::empty({1, 3, 3}, torch::kDouble);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[0][r][c] = m(r, c);
  return t;
}

TEST(EulerToRotation, IsRxRyRz) {
  const double rx = 0.3, ry = -0.7, rz = 1.1;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  const torch::Tensor r = EulerToRotation(torch::tensor({{rx, ry, rz}}, torch::kDouble));
  EXPECT_LT((r - ToTensor(expected)).abs().max().item<double>(), 1e-12);
}

TEST(InverseRigid, ComposesToIdentity) {
  const torch::Tensor pose =
      PoseVectorToMatrix(torch::tensor({{0.5, -0.2, 1.3, 0.1, 0.4, -0.3}}, torch::kDouble));
  const torch::Tensor product = InverseRigid(pose).bmm(pose);
  EXPECT_LT((product - torch::eye(4, torch::kDouble)).abs().max().item<double>(), 1e-12);
}

TEST(Warp, IdentityMotionReproducesTheImage) {
  torch::manual_seed(1);
  const torch::Tensor image = torch::rand({2, 3, 20, 30}, torch::kDouble);
  const torch::Tensor depth = torch::rand({2, 1, 20, 30}, torch::kDouble) * 10 + 1;
  Eigen::Matrix3d k;
  k << 25, 0, 14.5, 0, 25, 9.5, 0, 0, 1;
  const torch::Tensor ks = ToTensor(k).expand({2, 3, 3});
  const torch::Tensor identity = torch::eye(4, torch::kDouble).unsqueeze(0).expand({2, 4, 4});
  const WarpResult w = Warp(image, depth, identity, ks);
  EXPECT_LT((w.image - image).abs().max().item<double>(), 1e-9);
  EXPECT_EQ(w.valid.sum().item<double>(), 2 * 20 * 30);
}

TEST(Warp, PixelsCarriedOutOfViewAreInvalid) {
  const torch::Tensor image = torch::ones({1, 1, 10, 10}, torch::kDouble);
  const torch::Tensor depth = torch::full({1, 1, 10, 10}, 5.0, torch::kDouble);
  Eigen::Matrix3d k;
  k << 10, 0, 4.5, 0, 10, 4.5, 0, 0, 1;
  Pose shift = Pose::Identity();
  shift(0, 3) = 1.0;  // 1 m right at 5 m: 2 px; the source sees the target shifted left
  const WarpResult w = Warp(image, depth, ToTensor(shift), ToTensor(k));
  // u' = u + 2: the last two columns fall outside.
  EXPECT_EQ(w.valid.sum().item<double>(), 80);
  EXPECT_EQ(w.valid[0][0].slice(1, 8, 10).sum().item<double>(), 0);
}

// The geometry on real rendered frames: frame b warped into frame a with a's true depth and
// the true motion matches a on static pixels, and a 1 degree yaw error does not.
TEST(Warp, KnownDepthAndPoseWarpAGeneratedFrameOntoItsNeighbour) {
  synth::MotionOptions motion_options;
  motion_options.stop_interval_s = 0;
  const synth::DriveMotion motion = synth::DriveMotion::Generate(30.0, 11, motion_options);
  const synth::World world = synth::World::Build(motion, synth::SceneOptions{}, 111);
  const int width = 208, height = 64;
  const ingest::RawCalibration calib = synth::KittiLikeCalibration(width, height);
  auto camera_at = [&](double t) {
    synth::Camera c;
    c.k = calib.Intrinsics(2);
    c.width = width;
    c.height = height;
    c.world_from_cam = synth::WorldFromCamera(calib, motion.At(t).WorldFromImu(), 2);
    return c;
  };
  const synth::Camera ca = camera_at(6.0), cb = camera_at(6.1036);
  const synth::View va = synth::RenderView(world, world.CarsAt(6.0), ca);
  const synth::View vb = synth::RenderView(world, world.CarsAt(6.1036), cb);
  auto image_tensor = [](const cv::Mat& bgr) {
    torch::Tensor t = torch::empty({1, 3, bgr.rows, bgr.cols}, torch::kDouble);
    auto a = t.accessor<double, 4>();
    for (int v = 0; v < bgr.rows; ++v)
      for (int u = 0; u < bgr.cols; ++u)
        for (int c = 0; c < 3; ++c) a[0][c][v][u] = bgr.at<cv::Vec3b>(v, u)[2 - c] / 127.5 - 1.0;
    return t;
  };
  torch::Tensor depth = torch::empty({1, 1, height, width}, torch::kDouble);
  torch::Tensor statics = torch::zeros({1, 1, height, width}, torch::kDouble);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float z = va.depth.at<float>(v, u);
      depth[0][0][v][u] = z > 0 ? z : 1000.0;
      if (z > 0 && !va.moving.at<uint8_t>(v, u)) statics[0][0][v][u] = 1.0;
    }
  }
  const Pose b_from_a = idvo::InverseRigid(cb.world_from_cam) * ca.world_from_cam;
  auto error = [&](const Pose& source_from_target) {
    const WarpResult w =
        Warp(image_tensor(vb.bgr), depth, ToTensor(source_from_target), ToTensor(ca.k));
    const torch::Tensor m = w.valid * statics;
    return (((w.image - image_tensor(va.bgr)).abs() * m).sum() / (3 * m.sum())).item<double>();
  };
  const double truth = error(b_from_a);
  const Pose yawed =
      MakePose(Eigen::AngleAxisd(kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix(),
               Eigen::Vector3d::Zero()) *
      b_from_a;
  const double wrong = error(yawed);
  std::printf("warp L1 on [-1, 1] images: true pose %.4f, 1 deg yaw %.4f\n", truth, wrong);
  // Occlusion edges and bilinear blur leave a little; 0.04 is ~5 grey levels.
  EXPECT_LT(truth, 0.04);
  EXPECT_GT(wrong, 2.0 * truth);

  // The same pair seen in a mirror (the sampler's mirror augmentation): images, depth and mask
  // flipped, cx -> W - 1 - cx, the poses as M T M. It warps as well as the original, and the
  // unmirrored motion (a yaw the wrong way) does not.
  const torch::Tensor mirrored_a = image_tensor(va.bgr).flip({3});
  const torch::Tensor mirrored_b = image_tensor(vb.bgr).flip({3});
  const torch::Tensor mirrored_depth = depth.flip({3}), mirrored_statics = statics.flip({3});
  Eigen::Matrix3d mirrored_k = ca.k;
  mirrored_k(0, 2) = (width - 1) - mirrored_k(0, 2);
  auto mirrored_error = [&](const Pose& source_from_target) {
    const WarpResult w =
        Warp(mirrored_b, mirrored_depth, ToTensor(source_from_target), ToTensor(mirrored_k));
    const torch::Tensor m = w.valid * mirrored_statics;
    return (((w.image - mirrored_a).abs() * m).sum() / (3 * m.sum())).item<double>();
  };
  const Pose mirrored_b_from_a = idvo::InverseRigid(dataset::MirrorPose(cb.world_from_cam)) *
                                 dataset::MirrorPose(ca.world_from_cam);
  EXPECT_TRUE(mirrored_b_from_a.isApprox(dataset::MirrorPose(b_from_a), 1e-12));
  const double mirrored_truth = mirrored_error(mirrored_b_from_a);
  const double unmirrored = mirrored_error(b_from_a);
  std::printf("mirrored: true pose %.4f, the unmirrored pose %.4f\n", mirrored_truth, unmirrored);
  EXPECT_NEAR(mirrored_truth, truth, 0.1 * truth);
  EXPECT_GT(unmirrored, 2.0 * mirrored_truth);
  EXPECT_GT(mirrored_error(dataset::MirrorPose(yawed)), 2.0 * mirrored_truth);
}

Eigen::Matrix3d WorkingK() {
  Eigen::Matrix3d k;
  k << 241.7, 0, 204.2, 0, 246.3, 59.4, 0, 0, 1;  // KITTI's camera at 416x128
  return k;
}

// The frame reconstructed from the next one while driving forward at `speed` m/s for 0.1 s
// with yaw `yaw` rad: source_from_target moves points by -motion.
Pose ForwardMotion(double metres, double yaw_rad) {
  const Pose target_from_source =
      MakePose(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix(),
               Eigen::Vector3d(0, 0, metres));
  return idvo::InverseRigid(target_from_source);
}

TEST(Dhem, VanishesWithoutMotion) {
  const DhemWidths w = ComputeDhemWidths(WorkingK(), Pose::Identity(), 12.0, 416, 128, 1.0, 0.25);
  EXPECT_EQ(w.left_px, 0.0);
  EXPECT_EQ(w.right_px, 0.0);
  EXPECT_EQ(w.top_px, 0.0);
  EXPECT_EQ(w.bottom_px, 0.0);
}

TEST(Dhem, WidthsGrowWithSpeed) {
  double previous = 0.0;
  for (double metres : {0.3, 0.6, 1.0, 1.5}) {
    const DhemWidths w =
        ComputeDhemWidths(WorkingK(), ForwardMotion(metres, 0.0), 12.0, 416, 128, 1.0, 0.25);
    EXPECT_GT(w.left_px, previous) << metres;
    // KITTI's principal point is 3 px left of the centre: nearly symmetric bands.
    EXPECT_NEAR(w.left_px, w.right_px, 0.05 * w.left_px);
    EXPECT_GT(w.top_px, 0.0);
    EXPECT_GT(w.bottom_px, 0.0);
    previous = w.left_px;
  }
  // Reconstructing the later frame from the earlier one: the source sees more, no band.
  const DhemWidths back = ComputeDhemWidths(WorkingK(), idvo::InverseRigid(ForwardMotion(1.0, 0.0)),
                                            12.0, 416, 128, 1.0, 0.25);
  EXPECT_EQ(back.left_px + back.right_px, 0.0);
}

TEST(Dhem, YawShiftsWidthFromOneSideToTheOther) {
  const DhemWidths straight =
      ComputeDhemWidths(WorkingK(), ForwardMotion(1.0, 0.0), 12.0, 416, 128, 1.0, 0.25);
  // A positive rotation about y (pointing down) turns the camera right: the later frame
  // looks right, so more of the target's left border leaves its view.
  const DhemWidths turning_right =
      ComputeDhemWidths(WorkingK(), ForwardMotion(1.0, 0.02), 12.0, 416, 128, 1.0, 0.25);
  const DhemWidths turning_left =
      ComputeDhemWidths(WorkingK(), ForwardMotion(1.0, -0.02), 12.0, 416, 128, 1.0, 0.25);
  EXPECT_GT(turning_right.left_px, straight.left_px);
  EXPECT_LT(turning_right.right_px, straight.right_px);
  EXPECT_GT(turning_left.right_px, straight.right_px);
  EXPECT_LT(turning_left.left_px, straight.left_px);
  // The cap holds.
  const DhemWidths fast =
      ComputeDhemWidths(WorkingK(), ForwardMotion(8.0, 0.2), 12.0, 416, 128, 1.0, 0.25);
  EXPECT_LE(fast.left_px, 0.25 * 416);
  EXPECT_LE(fast.right_px, 0.25 * 416);
  EXPECT_LE(fast.top_px, 0.25 * 128);
}

// A bumpy surface seen by a camera: ICP recovers a small known motion of its cloud.
TEST(ProjectiveIcp, RecoversASmallRigidMotion) {
  PointGrid grid;
  grid.width = 80;
  grid.height = 60;
  grid.intrinsics << 60, 0, 39.5, 0, 60, 29.5, 0, 0, 1;
  const Eigen::Matrix3d k_inv = grid.intrinsics.inverse();
  auto depth_at = [](double u, double v) {
    return 6.0 + 0.8 * std::sin(u * 0.15) * std::cos(v * 0.2) + 0.01 * u;
  };
  std::vector<Eigen::Vector3d> source;
  for (int v = 0; v < grid.height; ++v) {
    for (int u = 0; u < grid.width; ++u) {
      const Eigen::Vector3d p = depth_at(u, v) * (k_inv * Eigen::Vector3d(u, v, 1));
      grid.points.push_back(p);
      if (u % 2 == 0 && v % 2 == 0 && u > 8 && u < 72 && v > 8 && v < 52) source.push_back(p);
    }
  }
  const Pose motion = MakePose(
      Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix(),
      Eigen::Vector3d(0.03, -0.02, 0.05));
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : source)
    moved.push_back(motion.topLeftCorner<3, 3>() * p + motion.topRightCorner<3, 1>());
  const IcpResult result = ProjectiveIcp(moved, grid, 10, 0.5);
  EXPECT_GT(result.matched, static_cast<int>(source.size() * 0.9));
  const Pose residual = result.correction * motion;
  const Eigen::Vector3d residual_translation = residual.topRightCorner<3, 1>();
  EXPECT_LT(residual_translation.norm(), 2e-3);
  const Eigen::Matrix3d residual_rotation = residual.topLeftCorner<3, 3>();
  EXPECT_LT(RotationAngle(residual_rotation), 2e-4);
}

}  // namespace
}  // namespace idvo::model
