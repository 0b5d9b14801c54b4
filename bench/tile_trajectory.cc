// Chains a KITTI trajectory `times` times end to end (tile k starts where tile k-1 ended),
// to measure how time and memory grow with trajectory length.
// Usage: idvo_tile_trajectory IN.txt TIMES OUT.txt
#include "common/error.h"
#include "common/file_io.h"
#include "evaluate/trajectory_io.h"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN.txt TIMES OUT.txt\n", argv[0]);
    return 2;
  }
  try {
    using namespace idvo::evaluate;
    const Trajectory in = ReadTrajectory(argv[1], TrajectoryFormat::kKitti);
    const int times = std::atoi(argv[2]);
    Trajectory out;
    idvo::Pose offset = idvo::Pose::Identity();
    for (int k = 0; k < times; ++k) {
      for (size_t i = 0; i < in.size(); ++i) {
        out.world_from_cam.push_back(offset * in.world_from_cam[i]);
        out.frame_ids.push_back(static_cast<int64_t>(out.frame_ids.size()));
      }
      offset = out.world_from_cam.back() * in.world_from_cam.front().inverse();
    }
    idvo::WriteFileAtomic(argv[3], FormatKitti(out), idvo::Replace::kForced);
  } catch (const idvo::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
