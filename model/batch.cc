#include "model/batch.h"

#include "common/error.h"

#include <thread>

namespace idvo::model {

torch::Tensor ImageToTensor(const cv::Mat& rgb) {
  const cv::Mat contiguous = rgb.isContinuous() ? rgb : rgb.clone();
  const torch::Tensor bytes =
      torch::from_blob(const_cast<uint8_t*>(contiguous.ptr<uint8_t>()),
                       {contiguous.rows, contiguous.cols, 3}, torch::kUInt8);
  return bytes.permute({2, 0, 1}).to(torch::kFloat).div(127.5).sub(1.0);
}

torch::Tensor DepthToTensor(const cv::Mat& depth) {
  const cv::Mat contiguous = depth.isContinuous() ? depth : depth.clone();
  return torch::from_blob(const_cast<float*>(contiguous.ptr<float>()),
                          {1, contiguous.rows, contiguous.cols}, torch::kFloat)
      .clone();
}

Batch ToBatch(const std::vector<dataset::Sample>& samples, const torch::Device& device) {
  std::vector<torch::Tensor> frames, intrinsics, steps, poses, depths;
  bool with_poses = !samples.empty(), with_depth = !samples.empty();
  for (const dataset::Sample& s : samples) {
    with_poses = with_poses && !s.poses.empty();
    with_depth = with_depth && !s.depths.empty();
  }
  for (const dataset::Sample& s : samples) {
    std::vector<torch::Tensor> window;
    for (const cv::Mat& f : s.frames) window.push_back(ImageToTensor(f));
    frames.push_back(torch::stack(window));
    torch::Tensor k = torch::empty({3, 3}, torch::kFloat);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k[r][c] = static_cast<float>(s.intrinsics(r, c));
    intrinsics.push_back(k);
    std::vector<float> dt;
    for (size_t i = 0; i + 1 < s.timestamps_s.size(); ++i)
      dt.push_back(static_cast<float>(s.timestamps_s[i + 1] - s.timestamps_s[i]));
    steps.push_back(torch::tensor(dt, torch::kFloat));
    if (with_poses) {
      torch::Tensor window_poses = torch::empty({static_cast<int64_t>(s.poses.size()), 4, 4});
      const Pose first_from_world = InverseRigid(s.poses.front());
      for (size_t i = 0; i < s.poses.size(); ++i) {
        const Pose first_from_cam = first_from_world * s.poses[i];
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c)
            window_poses[static_cast<int64_t>(i)][r][c] = static_cast<float>(first_from_cam(r, c));
      }
      poses.push_back(window_poses);
    }
    if (with_depth) {
      std::vector<torch::Tensor> window_depth;
      for (const cv::Mat& d : s.depths) window_depth.push_back(DepthToTensor(d));
      depths.push_back(torch::stack(window_depth));
    }
  }
  Batch b;
  b.frames = torch::stack(frames).to(device);
  b.intrinsics = torch::stack(intrinsics).to(device);
  b.dt_s = torch::stack(steps).to(device);
  if (with_poses) b.poses = torch::stack(poses).to(device);
  if (with_depth) b.depth = torch::stack(depths).to(device);
  std::vector<float> mirrored;
  bool any_mirrored = false;
  for (const dataset::Sample& s : samples) {
    mirrored.push_back(s.mirrored ? 1.0f : 0.0f);
    any_mirrored = any_mirrored || s.mirrored;
  }
  if (any_mirrored) b.mirrored = torch::tensor(mirrored, torch::kFloat).to(device);
  return b;
}

std::vector<PoseVector> PoseRows(const torch::Tensor& poses) {
  const torch::Tensor c = poses.detach().to(torch::kCPU, torch::kDouble).contiguous();
  std::vector<PoseVector> rows(static_cast<size_t>(c.size(0)));
  const double* p = c.data_ptr<double>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < 6; ++k) rows[i][k] = p[i * 6 + k];
  return rows;
}

torch::Device ResolveDevice(DeviceChoice device, int threads) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads > 0 ? threads : cores);
  if (device == DeviceChoice::kCpu) return torch::kCPU;
  if (device == DeviceChoice::kCuda) {
    if (!torch::cuda::is_available())
      throw InputError("--device cuda: no CUDA device is available to this LibTorch build");
    return torch::kCUDA;
  }
  return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
}

}  // namespace idvo::model
