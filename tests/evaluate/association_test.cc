#include "evaluate/association.h"

#include "common/error.h"

#include <gtest/gtest.h>

namespace idvo::evaluate {
namespace {

std::vector<std::pair<size_t, size_t>> AsPairs(const std::vector<IndexPair>& pairs) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& p : pairs) out.emplace_back(p.ref, p.est);
  return out;
}

TEST(AssociateTimestamps, EvoPairsEachShortStampWithTheNearestLongOne) {
  const std::vector<double> ref = {0.0, 0.1, 0.2, 0.3, 0.4};
  const std::vector<double> est = {0.004, 0.208, 0.5};
  // est is shorter: each est stamp takes its nearest ref stamp within 0.01 s.
  EXPECT_EQ(AsPairs(AssociateTimestamps(ref, est, 0.01, 0.0, AssociationMethod::kEvoNearest)),
            (std::vector<std::pair<size_t, size_t>>{{0, 0}, {2, 1}}));
}

TEST(AssociateTimestamps, EvoMayUseALongStampTwiceAndIncludesTheLimit) {
  const std::vector<double> ref = {1.0, 2.0, 3.0};
  const std::vector<double> est = {0.995, 1.005};  // both nearest to ref 1.0, |dt| = 0.005
  EXPECT_EQ(
      AsPairs(AssociateTimestamps(ref, est, 0.005 + 1e-12, 0.0, AssociationMethod::kEvoNearest)),
      (std::vector<std::pair<size_t, size_t>>{{0, 0}, {0, 1}}));
}

TEST(AssociateTimestamps, EvoTiesGoToTheEarlierStamp) {
  const std::vector<double> ref = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> est = {0.5, 10.0};
  EXPECT_EQ(AsPairs(AssociateTimestamps(ref, est, 0.6, 0.0, AssociationMethod::kEvoNearest)),
            (std::vector<std::pair<size_t, size_t>>{{0, 0}}));
}

TEST(AssociateTimestamps, TumGreedyUsesEachStampOnceClosestFirst) {
  const std::vector<double> ref = {1.0, 2.0, 3.0};
  const std::vector<double> est = {0.995, 1.003, 2.02};
  // 1.003 is closest to 1.0 and wins it; 0.995 is left without a pair; 2.02 is too far.
  EXPECT_EQ(AsPairs(AssociateTimestamps(ref, est, 0.01, 0.0, AssociationMethod::kTumGreedy)),
            (std::vector<std::pair<size_t, size_t>>{{0, 1}}));
}

TEST(AssociateTimestamps, TumGreedyLimitIsStrict) {
  const std::vector<double> ref = {1.0};
  const std::vector<double> est = {1.5};
  EXPECT_TRUE(AssociateTimestamps(ref, est, 0.5, 0.0, AssociationMethod::kTumGreedy).empty());
  EXPECT_EQ(AssociateTimestamps(ref, est, 0.5, 0.0, AssociationMethod::kEvoNearest).size(), 1u);
}

TEST(AssociateTimestamps, OffsetShiftsTheEstimate) {
  const std::vector<double> ref = {10.0, 10.1, 10.2};
  const std::vector<double> est = {0.0, 0.1, 0.2};
  for (auto method : {AssociationMethod::kEvoNearest, AssociationMethod::kTumGreedy}) {
    EXPECT_EQ(AssociateTimestamps(ref, est, 0.01, 10.0, method).size(), 3u);
    EXPECT_TRUE(AssociateTimestamps(ref, est, 0.01, 0.0, method).empty());
  }
}

Trajectory Straight(const std::vector<int64_t>& ids, const std::vector<double>& stamps) {
  Trajectory t;
  t.path = "traj.txt";
  for (size_t i = 0; i < ids.size(); ++i) {
    t.world_from_cam.push_back(
        MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, static_cast<double>(ids[i]))));
    t.frame_ids.push_back(ids[i]);
  }
  t.timestamps_s = stamps;
  return t;
}

TEST(MatchByFrame, PairsEqualIdsAndSkipsGaps) {
  const Trajectory gt = Straight({0, 1, 2, 3, 4}, {});
  const Trajectory pred = Straight({1, 3, 4, 9}, {});
  const PosePairs pairs = MatchByFrame(gt, pred);
  EXPECT_EQ(pairs.frame_ids, (std::vector<int64_t>{1, 3, 4}));
  EXPECT_EQ(pairs.gt_index, (std::vector<size_t>{1, 3, 4}));
  EXPECT_EQ(pairs.method, "frame-index");
}

TEST(MatchByFrame, NothingInCommonIsAnError) {
  const Trajectory gt = Straight({0, 1}, {});
  const Trajectory pred = Straight({5, 6}, {});
  try {
    MatchByFrame(gt, pred);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame index in common"), std::string::npos);
  }
}

TEST(MatchByTime, NothingAssociatesNamesTheRanges) {
  const Trajectory gt = Straight({0, 1}, {100.0, 100.1});
  const Trajectory pred = Straight({0, 1}, {100e9, 100.1e9});
  try {
    MatchByTime(gt, pred, AssociationMethod::kEvoNearest, 0.01, 0.0);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("traj.txt: no timestamp associates", 0), 0u) << m;
    EXPECT_NE(m.find("100.000000-100.100000 s"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace idvo::evaluate
