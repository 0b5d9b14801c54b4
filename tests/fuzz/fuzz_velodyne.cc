// Velodyne scans, velodyne_points/data/%010d.bin (ingest::ReadVelodyneScan), projected as the
// depth ground truth does (evaluate::ProjectScan, both duplicate rules, both depth values)
// with a fixed KITTI-like calibration.

#include "evaluate/depth_ground_truth.h"
#include "ingest/kitti_raw.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

idvo::ingest::RawCalibration KittiLikeCalibration() {
  idvo::ingest::RawCalibration c;
  for (auto& r : c.r_rect) r.setIdentity();
  for (auto& p : c.p_rect) {
    p.setZero();
    p(0, 0) = 721.5377;
    p(0, 2) = 609.5593;
    p(1, 1) = 721.5377;
    p(1, 2) = 172.854;
    p(2, 2) = 1.0;
  }
  c.p_rect[2](0, 3) = 44.85728;
  // cam0_from_velo: velodyne x forward, y left, z up -> camera z forward, x right, y down.
  idvo::Pose t = idvo::Pose::Identity();
  t.topLeftCorner<3, 3>() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  t(1, 3) = -0.08;
  t(2, 3) = -0.27;
  c.cam0_from_velo = t;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("0000000000.bin", data, size);
  static const ingest::RawCalibration calibration = KittiLikeCalibration();
  fuzz::RunReader([&] {
    const std::vector<ingest::VelodynePoint> points = ingest::ReadVelodyneScan(path);
    if (points.size() * 16 != size) throw std::logic_error("points do not match the file size");
    for (const auto duplicates :
         {evaluate::DuplicatePoints::kNearest, evaluate::DuplicatePoints::kSfmLearner}) {
      evaluate::GroundTruthProjection projection;
      projection.duplicates = duplicates;
      evaluate::ProjectScan(points, calibration, 2, 1242, 375, projection);
      projection.value = evaluate::DepthValue::kCameraZ;
      projection.pixel_offset = 0;
      evaluate::ProjectScan(points, calibration, 2, 1242, 375, projection);
    }
  });
  return 0;
}
