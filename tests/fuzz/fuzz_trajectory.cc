// Trajectory files: KITTI 12 and 13 columns, TUM (evaluate/trajectory_io.h), and the odometry
// benchmark's poses/NN.txt (ingest/kitti_dataset.h). Every format is tried on every input.

#include "evaluate/trajectory_io.h"
#include "ingest/kitti_dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("trajectory.txt", data, size);
  fuzz::RunReader([&] { evaluate::DetectFormat(path); });
  for (const evaluate::TrajectoryFormat format :
       {evaluate::TrajectoryFormat::kAuto, evaluate::TrajectoryFormat::kKitti,
        evaluate::TrajectoryFormat::kKittiIndexed, evaluate::TrajectoryFormat::kTum,
        evaluate::TrajectoryFormat::kSnippets}) {
    fuzz::RunReader([&] {
      const evaluate::Trajectory t = evaluate::ReadTrajectory(path, format);
      // What every caller relies on: one frame id per pose, stamps for TUM.
      if (t.frame_ids.size() != t.size()) throw std::logic_error("frame_ids size mismatch");
      if (t.format == evaluate::TrajectoryFormat::kTum && t.timestamps_s.size() != t.size())
        throw std::logic_error("TUM trajectory without one stamp per pose");
    });
  }
  fuzz::RunReader([&] { ingest::ReadOdometryPoses(path); });
  return 0;
}
