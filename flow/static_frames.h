#pragma once

#include "common/enum_names.h"
#include "common/fields.h"

#include <opencv2/core.hpp>

#include <string>

namespace idvo::flow {

// Dense optical flow methods of OpenCV, compared in bench/prepare.sh for speed and for how
// well their static-frame decisions match the truth.
IDVO_ENUM(FlowMethod, (kDis, "dis"),  // DIS (Kroeger et al. 2016), OpenCV's FAST preset
          (kFarneback, "farneback")   // Farneback 2003, pyramid of 3 levels
);

FlowMethod ParseFlowMethodName(const std::string& name);  // throws InputError

// The robust flow magnitude between two consecutive frames (8-bit grey, same size): the
// median over the image of |flow| in pixels. A camera that has not moved gives ~0 even with
// other cars moving in view (they cover a minority of pixels).
double MedianFlowMagnitude(const cv::Mat& previous_gray, const cv::Mat& next_gray,
                           FlowMethod method);

struct StaticOptions {
  FlowMethod method = FlowMethod::kDis;
  // Median |flow| below this is static, in pixels of a 416-pixel-wide image (SfMLearner's
  // working size; scaled to the actual width, so the decision does not depend on it). 0.05 px
  // separates a stopped camera (sensor noise alone: ~0.01 px with DIS at 1 grey level of
  // noise) from the slow creep that ends a stop (bench/prepare.sh sweeps it).
  double threshold_px = 0.05;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = StaticOptions;
    v(IDVO_FIELD(S, method)
          .Key("flow_method")
          .Flag("--flow")
          .Help("Optical flow: dis or farneback"));
    v(IDVO_FIELD(S, threshold_px)
          .Key("static_threshold_px")
          .Flag("--static-threshold")
          .AtLeast(0.0)
          .Unit("px per 416 px of image width")
          .Help("Median flow below which a frame is static"));
  }
};

}  // namespace idvo::flow
