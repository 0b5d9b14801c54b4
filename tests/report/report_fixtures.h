#pragma once

// Evaluations written the way `idvo evaluate pose --json FILE --csv-dir DIR` writes them, for
// the report's suites.

#include "common/file_io.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_report.h"
#include "tests/test_support.h"

#include <opencv2/core.hpp>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace idvo::testing {

// The ground truth with a saw-tooth of snippet-wise estimates: every `period` frames the
// position jumps back by `jump` metres along the motion (plus small noise).
inline std::vector<Pose> SawTooth(const std::vector<Pose>& gt, double jump, size_t period,
                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Pose> out = gt;
  for (size_t i = 1; i < gt.size(); ++i) {
    const Eigen::Vector3d step = gt[i].block<3, 1>(0, 3) - gt[i - 1].block<3, 1>(0, 3);
    const double phase = static_cast<double>(i % period) / static_cast<double>(period) - 0.5;
    out[i].block<3, 1>(0, 3) += phase * jump * step.normalized();
    for (int a = 0; a < 3; ++a) out[i](a, 3) += noise(rng);
  }
  return out;
}

// Evaluates `pred` against `gt` (KITTI files written into `dir`, sequence `seq`) and writes
// <stem>.json and <stem>_csv/ beside each other. Returns the JSON's path.
inline std::string WritePoseEvaluation(const TempDir& dir, const std::string& stem,
                                       const std::vector<Pose>& gt, const std::vector<Pose>& pred,
                                       const std::string& seq) {
  evaluate::PoseEvalOptions o;
  o.gt_path = dir.Write(stem + "_gt_" + seq + ".txt", KittiText(gt));
  o.pred_path = dir.Write(stem + "_pred_" + seq + ".txt", KittiText(pred));
  o.name = seq;
  const evaluate::PoseReport report = evaluate::EvaluatePose(o);
  for (const auto& [name, content] : evaluate::PoseReportCsv(report)) {
    WriteFileAtomic(dir.File(stem + "_csv/" + name), content, Replace::kForced);
  }
  return dir.Write(stem + ".json", evaluate::PoseReportJson(report, stem + "_csv"));
}

// Pixels within `tolerance` (per channel) of the colour "#rrggbb" in a BGR image.
inline size_t PixelsOf(const cv::Mat& bgr, const std::string& hex, int tolerance = 40) {
  const int r = std::stoi(hex.substr(1, 2), nullptr, 16);
  const int g = std::stoi(hex.substr(3, 2), nullptr, 16);
  const int b = std::stoi(hex.substr(5, 2), nullptr, 16);
  size_t n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[0] - b) <= tolerance && std::abs(p[1] - g) <= tolerance &&
           std::abs(p[2] - r) <= tolerance;
    }
  }
  return n;
}

}  // namespace idvo::testing
