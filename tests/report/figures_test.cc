// The numbers behind the report's plots.
#include "report/figures.h"

#include "report/depth_images.h"
#include "report/report.h"
#include "tests/report/report_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo::report {
namespace {

using testing::TempDir;

TEST(Quantiles, InterpolateLikeNumPy) {
  // numpy.percentile([1..10], [5, 25, 50, 75, 95]) = 1.45, 3.25, 5.5, 7.75, 9.55
  std::vector<double> v = {10, 9, 8, 7, 6, 5, 4, 3, 2, 1, NAN};
  const Quantiles q = ComputeQuantiles(v);
  EXPECT_EQ(q.count, 10u);
  EXPECT_DOUBLE_EQ(q.p05, 1.45);
  EXPECT_DOUBLE_EQ(q.q1, 3.25);
  EXPECT_DOUBLE_EQ(q.median, 5.5);
  EXPECT_DOUBLE_EQ(q.q3, 7.75);
  EXPECT_DOUBLE_EQ(q.p95, 9.55);
  EXPECT_DOUBLE_EQ(q.mean, 5.5);
  EXPECT_EQ(ComputeQuantiles({NAN}).count, 0u);
  EXPECT_TRUE(std::isnan(Percentile({}, 50)));
}

TEST(Histogram, CountsPercentagesAndFoldsOutliersIntoTheEnds) {
  const Histogram h = MakeHistogram({0.1, 0.2, 0.6, 0.99, 1.0, 5.0, -1.0, NAN}, 0.0, 1.0, 2);
  EXPECT_EQ(h.edges, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(h.count, 7u);
  EXPECT_EQ(h.above, 1u);
  EXPECT_EQ(h.below, 1u);
  // [0, 0.5): 0.1, 0.2, -1 (below) = 3; [0.5, 1]: 0.6, 0.99, 1.0, 5 (above) = 4.
  EXPECT_DOUBLE_EQ(h.percent[0], 300.0 / 7.0);
  EXPECT_DOUBLE_EQ(h.percent[1], 400.0 / 7.0);
}

TEST(TopViewAxes, DropsTheAxisOfLeastExtent) {
  EXPECT_EQ(TopViewAxes({0, 100}, {0, 2}, {0, 300}), std::make_pair(0, 2));  // KITTI: x, z
  EXPECT_EQ(TopViewAxes({0, 100}, {0, 50}, {0, 1}), std::make_pair(0, 1));   // TUM-like: x, y
  EXPECT_EQ(TopViewAxes({0, 1}, {0, 50}, {0, 9}), std::make_pair(1, 2));
}

TEST(CentredWindow, IsTheMiddleOfTheSequence) {
  std::vector<double> t;
  for (int i = 0; i <= 1000; ++i) t.push_back(i * 0.1);  // 0..100 s
  const auto [a, b] = CentredWindow(t, 20.0);
  EXPECT_EQ(a, 400u);  // 40 s
  EXPECT_EQ(b, 601u);  // up to and with 60 s
  EXPECT_EQ(CentredWindow(t, 500.0), std::make_pair(size_t{0}, t.size()));
}

TEST(ChooseDepthSamples, LowestMedianHighestThenEvenlySpaced) {
  const std::vector<double> abs_rel = {0.3, 0.1, 0.5, 0.2, 0.4};
  const std::vector<double> index = {10, 11, 12, 13, 14};
  const auto three = ChooseDepthSamples(abs_rel, index, 3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_EQ(three[0], std::make_pair(size_t{11}, std::string("lowest abs_rel")));
  EXPECT_EQ(three[1], std::make_pair(size_t{10}, std::string("median abs_rel")));
  EXPECT_EQ(three[2], std::make_pair(size_t{12}, std::string("highest abs_rel")));
  EXPECT_EQ(ChooseDepthSamples(abs_rel, index, 1).size(), 1u);
  const auto all = ChooseDepthSamples(abs_rel, index, 5);
  ASSERT_EQ(all.size(), 5u);
  EXPECT_EQ(all[3], std::make_pair(size_t{13}, std::string("abs_rel rank 2 of 5")));
  EXPECT_EQ(ChooseDepthSamples(abs_rel, index, 9).size(), 5u);  // no image twice
  EXPECT_TRUE(ChooseDepthSamples(std::vector<double>{}, std::vector<double>{}, 3).empty());
  // Images without a finite abs_rel are not ranked (NaN would break the order).
  const auto finite = ChooseDepthSamples({NAN, 0.3, 0.1, NAN, 0.2}, {0, 1, 2, 3, 4}, 3);
  ASSERT_EQ(finite.size(), 3u);
  EXPECT_EQ(finite[0].first, 2u);
  EXPECT_EQ(finite[1].first, 4u);
  EXPECT_EQ(finite[2], std::make_pair(size_t{1}, std::string("highest abs_rel")));
}

// The pose figures of two methods on one sequence: the plots show the CSV's numbers.
TEST(PoseFigures, DrawEachMethodOnEverySequencePlot) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(600, 3);
  std::vector<PoseInput> inputs = {
      LoadPoseInput("exact=" + testing::WritePoseEvaluation(dir, "a", gt, gt, "04")),
      LoadPoseInput("sawtooth=" + testing::WritePoseEvaluation(
                                      dir, "b", gt, testing::SawTooth(gt, 0.6, 5, 1), "04"))};
  const std::vector<Figure> figures = PoseFigures(inputs, 20.0);
  std::vector<std::string> ids;
  for (const Figure& f : figures) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"trajectory_04", "speed_04", "speed_zoom_04",
                                           "yaw_rate_04", "yaw_rate_zoom_04", "acceleration_04",
                                           "jerk_04", "t_rel_length", "r_rel_length", "t_rel_speed",
                                           "r_rel_speed", "snippet_ate"}));
  // Trajectory: ground truth + 2 methods, x and z of the camera (KITTI axes).
  const Plot& traj = figures[0].plot;
  ASSERT_EQ(traj.series.size(), 3u);
  EXPECT_EQ(traj.x_label, "x (m)");
  EXPECT_EQ(traj.y_label, "z (m)");
  EXPECT_TRUE(traj.equal_aspect);
  EXPECT_EQ(traj.series[0].x.size(), 600u);
  EXPECT_DOUBLE_EQ(traj.series[0].y[300], gt[300](2, 3));
  EXPECT_NEAR(traj.series[1].x[300], gt[300](0, 3), 1e-9);  // the exact method lies on it
  // The zoom spans 20 s in the middle of the 59.9 s sequence: 19.95-39.95 s, frames 200-399.
  const Plot& zoom = figures[2].plot;
  EXPECT_EQ(zoom.series[0].x.size(), 200u);
  EXPECT_NEAR(zoom.series[0].x.front(), 20.0, 1e-9);
  // The saw-tooth shows as a rougher speed curve than the exact estimate's.
  auto roughness = [](const std::vector<double>& v) {
    double sum = 0;
    size_t n = 0;
    for (size_t i = 1; i < v.size(); ++i) {
      if (std::isfinite(v[i]) && std::isfinite(v[i - 1])) {
        sum += std::abs(v[i] - v[i - 1]);
        ++n;
      }
    }
    return sum / static_cast<double>(n);
  };
  EXPECT_GT(roughness(zoom.series[2].y), 5.0 * roughness(zoom.series[1].y));
  // Histograms mark the typical value and hold percentages summing to 100.
  const Plot& jerk = figures[6].plot;
  ASSERT_EQ(jerk.vertical_lines.size(), 1u);
  EXPECT_DOUBLE_EQ(jerk.vertical_lines[0].x,
                   inputs[0].doc["settings"]["smoothness"]["jerk_limit_mps3"].get<double>());
  double total = 0;
  for (double v : jerk.series[2].y) total += v;
  EXPECT_NEAR(total, 100.0, 1e-9);
  // Box plot: one box per method, from the snippet CSV.
  const Plot& boxes = figures.back().plot;
  ASSERT_EQ(boxes.boxes.size(), 2u);
  EXPECT_EQ(boxes.boxes[0].count, inputs[0].doc["sequences"][0]["snippet_ate"]["windows"]);
  EXPECT_NEAR(boxes.boxes[1].mean,
              inputs[1].doc["sequences"][0]["snippet_ate"]["mean"].get<double>(), 1e-12);
}

// Edge cases: a zoom too short to hold two samples, sequence names that map to one id, and
// more methods than colours.
TEST(PoseFigures, EdgeCasesDrawNothingBroken) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(120, 4);
  std::vector<PoseInput> inputs;
  for (int m = 0; m < 10; ++m) {
    const std::string seq = m % 2 ? "x y" : "x_y";
    inputs.push_back(
        LoadPoseInput("m" + std::to_string(m) + "=" +
                      testing::WritePoseEvaluation(dir, "e" + std::to_string(m), gt,
                                                   testing::SawTooth(gt, 0.1 * m, 5, m), seq)));
  }
  const std::vector<Figure> figures = PoseFigures(inputs, 0.05);  // 0.05 s: < 2 samples
  size_t dashed = 0;
  for (const Figure& f : figures) {
    EXPECT_EQ(f.id.find("zoom"), std::string::npos) << f.id;
    const std::string svg = RenderSvg(f.plot);
    EXPECT_EQ(svg.find("nan"), std::string::npos) << f.id;
    EXPECT_EQ(svg.find("height=\"-"), std::string::npos) << f.id;
    for (const Series& s : f.plot.series) dashed += s.dashed;
  }
  EXPECT_GT(dashed, 0u);  // methods 9 and 10 reuse colours, dashed
  // Both sequence names become "x_y" in ids; the page keeps them apart.
  ReportInputs all;
  all.pose = inputs;
  const ReportFiles files = BuildReport(all, ReportSettings{}, true);
  EXPECT_EQ(files.html.find("id=\"fig-trajectory_x_y\""),
            files.html.rfind("id=\"fig-trajectory_x_y\""));
  EXPECT_NE(files.html.find("id=\"fig-trajectory_x_y_2\""), std::string::npos);
  EXPECT_TRUE(files.png.count("trajectory_x_y.png") && files.png.count("trajectory_x_y_2.png"));
}

TEST(RunFigures, OnePlotPerLossTermAndTheValidationCurve) {
  TempDir dir;
  dir.Write("run/log.csv",
            "iteration,elapsed_s,total,inertia,rec,iterations_per_s\n1,0.5,2.0,0.1,1.9,2\n"
            "2,1.0,1.5,0.1,1.4,2\n");
  dir.Write("run/validation.csv",
            "iteration,loss,snippet_ate,snippet_ate_std,mean_odometry_ate,windows\n"
            "2,1.2,0.3,0.1,0.2,40\n");
  const std::vector<Figure> figures = RunFigures({LoadRunInput(dir.File("run"))});
  ASSERT_EQ(figures.size(), 4u);
  EXPECT_EQ(figures[0].id, "loss_total");
  EXPECT_EQ(figures[1].id, "loss_inertia");
  EXPECT_EQ(figures[2].id, "loss_rec");
  EXPECT_EQ(figures[0].plot.series[0].y, (std::vector<double>{2.0, 1.5}));
  EXPECT_EQ(figures[3].id, "validation_snippet_ate");
  ASSERT_EQ(figures[3].plot.series.size(), 2u);  // the run and its mean-odometry baseline
  EXPECT_TRUE(figures[3].plot.series[1].dashed);
}

}  // namespace
}  // namespace idvo::report
