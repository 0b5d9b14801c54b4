// Scores a prediction against ground truth through the installed C++ API and prints
// "windows=<n> ate=<mean> t_rel=<%>", or the error line and exit 1.
#include "common/error.h"
#include "evaluate/evaluate.h"

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer GT PRED\n");
    return 2;
  }
  try {
    const idvo::evaluate::Trajectory gt = idvo::evaluate::ReadTrajectory(argv[1]);
    const idvo::evaluate::Trajectory pred = idvo::evaluate::ReadTrajectory(argv[2]);
    const idvo::evaluate::PosePairs pairs = idvo::evaluate::MatchByFrame(gt, pred);
    const auto ate = idvo::evaluate::SnippetAteFromPairs(pairs, gt.frame_ids, 5);
    size_t skipped = 0;
    idvo::evaluate::KittiOptions kitti;
    kitti.lengths_m = {10, 20};
    const auto result = idvo::evaluate::SummarizeKitti(
        idvo::evaluate::KittiSegments(gt.world_from_cam, pairs, kitti, &skipped), skipped, kitti);
    std::printf("windows=%zu ate=%.6g t_rel=%.6g\n", ate.windows.size(), ate.mean,
                result.t_rel_pct);
  } catch (const idvo::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
