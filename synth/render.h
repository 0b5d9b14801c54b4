#pragma once

#include "common/fields.h"
#include "common/geometry.h"
#include "ingest/kitti_raw.h"
#include "synth/screen_bins.h"
#include "synth/world.h"

#include <opencv2/core.hpp>

#include <vector>

namespace idvo::synth {

struct View {
  cv::Mat bgr;     // CV_8UC3 (OpenCV channel order)
  cv::Mat depth;   // CV_32F, metres along the optical axis (z), 0 where nothing (sky)
  cv::Mat moving;  // CV_8U, 255 where a moving car is seen
};

// Ray casts one image (rows in parallel with TBB; the result does not depend on the number
// of threads), the scene binned into screen tiles first (ScreenBins). `cars` are the moving
// cars at the image's time.
View RenderView(const World& world, const std::vector<Box>& cars, const Camera& camera);
// The same into `view`, whose buffers are reused when they already have the image's shape (a
// fresh 1242x375 view is ~900 pages for the kernel to fault in and zero, every frame).
void RenderView(const World& world, const std::vector<Box>& cars, const Camera& camera, View* view);

// The simulated HDL-64E: 64 beams from +2.0 deg down to -24.33 deg (upper block 1/3 deg,
// lower block 1/2 deg apart), one revolution in `azimuth_step_deg` steps: 0.17 deg as the
// HDL-64E S2 spinning at 10 Hz (1.3 M points/s: ~2100 firings per beam and revolution, which
// is why KITTI's scans hold ~120k points); keeping every `beam_step`-th beam subsamples.
struct VelodyneModel {
  double azimuth_step_deg = 0.17;
  int beam_step = 1;
  double max_range_m = 120.0;
  double min_range_m = 0.9;
  // Returns weaker than this are dropped: (0.2 + reflectance) * cos(incidence) * (20 m / r)^2.
  double min_return_power = 0.05;

  // The two a user sets (synth's flags, recorded in synth.json); the sensor's constants are not.
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = VelodyneModel;
    v(IDVO_FIELD(S, azimuth_step_deg)
          .Key("velodyne_azimuth_step_deg")
          .Flag("--velodyne-azimuth-step")
          .Above(0.0)
          .AtMost(10.0)
          .Unit("deg")
          .Help("Velodyne azimuth step (0.17 = the HDL-64E S2 at 10 Hz, as KITTI)"));
    v(IDVO_FIELD(S, beam_step)
          .Key("velodyne_beam_step")
          .Flag("--velodyne-beam-step")
          .Range(1, 64)
          .Help("Keep every N-th of the 64 beams"));
  }
};
std::vector<double> VelodyneElevationsDeg();

// One scan in the Velodyne frame (x forward, y left, z up), rendered at one instant (no
// rolling motion distortion), points ordered by azimuth then beam.
std::vector<ingest::VelodynePoint> ScanVelodyne(const World& world, const std::vector<Box>& cars,
                                                const Pose& world_from_velo,
                                                const VelodyneModel& model);

}  // namespace idvo::synth
