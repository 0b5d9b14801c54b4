#include "synth/render.h"

#include "synth/shading.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace idvo::synth {

View RenderView(const World& world, const std::vector<Box>& cars, const Camera& camera) {
  View view;
  RenderView(world, cars, camera, &view);
  return view;
}

void RenderView(const World& world, const std::vector<Box>& cars, const Camera& camera, View* out) {
  View& view = *out;
  view.bgr.create(camera.height, camera.width, CV_8UC3);  // no-ops when already that shape
  view.depth.create(camera.height, camera.width, CV_32F);
  view.moving.create(camera.height, camera.width, CV_8U);
  const ScreenBins bins(world, cars, camera);
  const double pixel_angle = 1.0 / camera.k(0, 0);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, camera.height), [&](const tbb::blocked_range<int>& rows) {
        for (int v = rows.begin(); v < rows.end(); ++v) {
          auto* bgr = view.bgr.ptr<uint8_t>(v);
          auto* depth = view.depth.ptr<float>(v);
          auto* moving = view.moving.ptr<uint8_t>(v);
          for (int u = 0; u < camera.width; ++u) {
            // The ray parameter is the depth (the direction's camera z is 1).
            const Ray ray = bins.PixelRay(u, v);
            Hit hit;
            Rgb rgb;
            if (bins.Intersect(ray, u, v, 1e-4, 1e9, &hit)) {
              // The footprint t |d| / f / max(cos, 1/4), with cos = |n . d| / |d| (in float:
              // it only sets how far textures are band-limited).
              const float length2 = static_cast<float>(ray.direction.squaredNorm());
              const float cosine_length =
                  static_cast<float>(std::abs(hit.normal.dot(ray.direction)));
              const double footprint =
                  static_cast<double>(static_cast<float>(hit.t * pixel_angle) * length2 /
                                      std::max(cosine_length, 0.25f * std::sqrt(length2)));
              rgb = Shade(world, hit, footprint);
              depth[u] = static_cast<float>(hit.t);
              moving[u] = 0;
              if (hit.material == Material::kCar) {
                for (const Box& car : cars) moving[u] = car.seed == hit.seed ? 255 : moving[u];
              }
            } else {
              rgb = SkyColor(world, ray.direction, pixel_angle);
              depth[u] = 0.0f;
              moving[u] = 0;
            }
            const Eigen::Array4i byte = (rgb * 255.0f + 0.5f).cast<int>();  // rounds: >= 0
            bgr[3 * u + 0] = static_cast<uint8_t>(byte[2]);
            bgr[3 * u + 1] = static_cast<uint8_t>(byte[1]);
            bgr[3 * u + 2] = static_cast<uint8_t>(byte[0]);
          }
        }
      });
}

std::vector<double> VelodyneElevationsDeg() {
  std::vector<double> elevations;
  for (int i = 0; i < 32; ++i) elevations.push_back(2.0 - i * (10.33 / 31.0));
  for (int i = 0; i < 32; ++i) elevations.push_back(-8.83 - i * (15.5 / 31.0));
  return elevations;
}

std::vector<ingest::VelodynePoint> ScanVelodyne(const World& world, const std::vector<Box>& cars,
                                                const Pose& world_from_velo,
                                                const VelodyneModel& model) {
  std::vector<double> elevations;
  const std::vector<double> all = VelodyneElevationsDeg();
  for (size_t i = 0; i < all.size(); i += static_cast<size_t>(std::max(1, model.beam_step))) {
    elevations.push_back(all[i] * kDegToRad);
  }
  std::vector<double> cos_elevation, sin_elevation;
  for (double elevation : elevations) {
    cos_elevation.push_back(std::cos(elevation));
    sin_elevation.push_back(std::sin(elevation));
  }
  const int columns = static_cast<int>(std::lround(360.0 / model.azimuth_step_deg));
  const Eigen::Matrix3d rotation = world_from_velo.topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = world_from_velo.topRightCorner<3, 1>();
  const ScanBins bins(world, cars, world_from_velo, columns, model.azimuth_step_deg * kDegToRad,
                      model.max_range_m);
  std::vector<std::vector<ingest::VelodynePoint>> per_column(static_cast<size_t>(columns));
  tbb::parallel_for(tbb::blocked_range<int>(0, columns), [&](const tbb::blocked_range<int>& range) {
    for (int c = range.begin(); c < range.end(); ++c) {
      // Azimuth from +x (forward) counter-clockwise, scanning from behind like the sensor.
      const double azimuth = kPi - c * model.azimuth_step_deg * kDegToRad;
      const double cos_azimuth = std::cos(azimuth), sin_azimuth = std::sin(azimuth);
      auto& out = per_column[static_cast<size_t>(c)];
      out.reserve(elevations.size());
      for (size_t b = 0; b < elevations.size(); ++b) {
        const Eigen::Vector3d d_velo(cos_elevation[b] * cos_azimuth, cos_elevation[b] * sin_azimuth,
                                     sin_elevation[b]);
        Ray ray{origin, rotation * d_velo};
        Hit hit;
        if (!bins.Intersect(ray, c, model.min_range_m, model.max_range_m, &hit)) continue;
        // The return is lost when too little light comes back: a dark or grazing surface far
        // away (the received power falls with the square of the range). This is why a real
        // HDL-64E scan of a street holds ~120k points, not one per beam and azimuth.
        const double cosine = std::abs(hit.normal.dot(ray.direction));  // unit direction
        const double geometry = cosine * (20.0 * 20.0) / (hit.t * hit.t);
        if (1.2 * geometry < model.min_return_power) continue;  // lost even at reflectance 1
        const float reflectance = Reflectance(hit);
        if ((0.2 + reflectance) * geometry < model.min_return_power) continue;
        const Eigen::Vector3d p = hit.t * d_velo;
        out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()), reflectance});
      }
    }
  });
  std::vector<ingest::VelodynePoint> points;
  size_t total = 0;
  for (const auto& column : per_column) total += column.size();
  points.reserve(total);
  for (const auto& column : per_column) points.insert(points.end(), column.begin(), column.end());
  return points;
}

}  // namespace idvo::synth
