#include "flow/travel_direction.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

namespace idvo::flow {

std::optional<std::array<double, 3>> PairTravelDirection(const cv::Mat& previous_gray,
                                                         const cv::Mat& next_gray,
                                                         const cv::Matx33d& k,
                                                         const TravelDirectionOptions& o) {
  CV_Assert(previous_gray.type() == CV_8UC1 && next_gray.type() == CV_8UC1 &&
            previous_gray.size() == next_gray.size());
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(previous_gray, corners, o.corners, 0.01, 4.0);
  if (static_cast<int>(corners.size()) < o.min_tracked) return std::nullopt;
  std::vector<cv::Point2f> tracked;
  std::vector<uint8_t> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(previous_gray, next_gray, corners, tracked, status, error,
                           cv::Size(o.window_px, o.window_px));
  std::vector<cv::Point2f> a, b;
  std::vector<float> moved;
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!status[i]) continue;
    a.push_back(corners[i]);
    b.push_back(tracked[i]);
    moved.push_back(static_cast<float>(cv::norm(tracked[i] - corners[i])));
  }
  if (static_cast<int>(a.size()) < o.min_tracked) return std::nullopt;
  std::nth_element(moved.begin(), moved.begin() + static_cast<std::ptrdiff_t>(moved.size() / 2),
                   moved.end());
  const double scale = previous_gray.cols / 416.0;
  if (moved[moved.size() / 2] < o.min_flow_px * scale) return std::nullopt;
  cv::Mat inliers;
  const cv::Mat e = cv::findEssentialMat(a, b, cv::Mat(k), cv::RANSAC, 0.999,
                                         o.ransac_threshold_px * scale, inliers);
  if (e.rows != 3 || e.cols != 3) return std::nullopt;  // none, or several candidates stacked
  cv::Mat r, t;
  if (cv::recoverPose(e, a, b, cv::Mat(k), r, t, inliers) < o.min_tracked) return std::nullopt;
  // recoverPose: x_next = R x_previous + t, so the next camera's centre in the previous
  // camera's frame is -R^T t.
  cv::Mat centre = -r.t() * t;
  std::array<double, 3> d = {centre.at<double>(0), centre.at<double>(1), centre.at<double>(2)};
  if (d[2] < 0) d = {-d[0], -d[1], -d[2]};
  if (!(d[2] > 0)) return std::nullopt;
  return d;
}

TravelDirection MedianTravelDirection(const std::vector<std::array<double, 3>>& directions) {
  TravelDirection out;
  out.pairs = directions.size();
  if (directions.empty()) return out;
  auto median = [&](int j) {
    std::vector<double> ratio;
    for (const auto& d : directions) ratio.push_back(d[j] / d[2]);
    const auto middle = ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2);
    std::nth_element(ratio.begin(), middle, ratio.end());
    if (ratio.size() % 2 == 1) return *middle;
    return 0.5 * (*middle + *std::max_element(ratio.begin(), middle));
  };
  out.x_over_z = median(0);
  out.y_over_z = median(1);
  return out;
}

}  // namespace idvo::flow
