#include "flow/static_frames.h"

#include "common/error.h"

#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace idvo::flow {

FlowMethod ParseFlowMethodName(const std::string& name) {
  return ParseEnumName<FlowMethod>(name, "flow method");
}

double MedianFlowMagnitude(const cv::Mat& previous_gray, const cv::Mat& next_gray,
                           FlowMethod method) {
  CV_Assert(previous_gray.type() == CV_8UC1 && next_gray.type() == CV_8UC1 &&
            previous_gray.size() == next_gray.size());
  cv::Mat flow;
  if (method == FlowMethod::kDis) {
    // One instance per thread: DISOpticalFlow keeps internal buffers.
    thread_local cv::Ptr<cv::DISOpticalFlow> dis =
        cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
    dis->calc(previous_gray, next_gray, flow);
  } else {
    cv::calcOpticalFlowFarneback(previous_gray, next_gray, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
  }
  std::vector<float> magnitude;
  magnitude.reserve(flow.total());
  for (int v = 0; v < flow.rows; ++v) {
    const cv::Vec2f* row = flow.ptr<cv::Vec2f>(v);
    for (int u = 0; u < flow.cols; ++u) magnitude.push_back(std::hypot(row[u][0], row[u][1]));
  }
  const auto middle = magnitude.begin() + static_cast<std::ptrdiff_t>(magnitude.size() / 2);
  std::nth_element(magnitude.begin(), middle, magnitude.end());
  return *middle;
}

}  // namespace idvo::flow
