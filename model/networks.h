#pragma once

// The two networks of iDVO (protocols §5): DispNet for depth, and the pose network (the
// RCNN of the paper, or SfMLearner's snippet network for the baseline preset) with its
// explainability decoder.

#include "model/options.h"

#include <torch/torch.h>

#include <vector>

namespace idvo::model {

// A stride-2 up-convolution (ConvTranspose2d, kernel 3, padding 1, output padding 1) + ReLU.
// Its parameters are a ConvTranspose2d's, but the forward pass computes the same output as
// four sub-pixel convolutions (1x1, 1x2, 2x1, 2x2 taps of the kernel) interleaved: LibTorch's
// CPU transposed convolution has no oneDNN path and is ~10x slower than this.
class UpConvImpl : public torch::nn::Module {
 public:
  UpConvImpl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::ConvTranspose2d conv{nullptr};
};
TORCH_MODULE(UpConv);

// ConvTranspose2d(kernel 3, stride 2, padding 1, output padding 1) of `x` [N, C, h, w] with
// `weight` [C, O, 3, 3] and `bias` [O], computed by sub-pixel convolutions: [N, O, 2h, 2w].
torch::Tensor SubPixelTransposedConv(const torch::Tensor& x, const torch::Tensor& weight,
                                     const torch::Tensor& bias);

// DispNet (SfMLearner's DispNetS): seven stride-2 convolution pairs (channels 32 ... 512,
// kernels 7, 7, 5, 5, then 3), up-convolutions with skip connections, and disparity
// `10 * sigmoid(x) + 0.01` at 1/8, 1/4, 1/2 and full scale.
class DispNetImpl : public torch::nn::Module {
 public:
  explicit DispNetImpl(const NetworkOptions& options);
  // images: [B, 3, H, W] in [-1, 1]. Returns disparities, finest first: [B, 1, H/2^s, W/2^s]
  // for s = 0..3 (sizes rounded as the convolutions round them).
  std::vector<torch::Tensor> forward(const torch::Tensor& images);

 private:
  std::vector<torch::nn::Sequential> down_;
  std::vector<UpConv> up_;
  std::vector<torch::nn::Sequential> iconv_;
  std::vector<torch::nn::Conv2d> predict_;  // for iconv4 .. iconv1
};
TORCH_MODULE(DispNet);

// LSTM state carried between windows: [layers, B, hidden] each.
struct LstmState {
  torch::Tensor h;
  torch::Tensor c;
  bool defined() const { return h.defined(); }
};

struct PoseOutput {
  // "idvo": [B, F-1, 6], pair k = prev_from_curr of frames (k, k+1): translation, then
  // Euler angles (rx, ry, rz) in radians. "sfmlearner": [B, F-1, 6], source_from_target
  // for each source in frame order with the target (the middle frame) left out.
  torch::Tensor poses;
  // Explainability masks, finest first (s = 0..3): [B, R, H/2^s, W/2^s] in (0, 1), one
  // channel per reconstruction. "idvo": R = 2 (F-1), channel 2k reconstructs frame k from
  // k+1 and channel 2k+1 frame k+1 from k. "sfmlearner": R = F-1, channel i reconstructs
  // the target from source i. Empty without the explainability decoder.
  std::vector<torch::Tensor> masks;
  LstmState state;  // "idvo" with rcnn: the state after the last pair
};

// The pose head's scaled outputs [..., 6] (tx ty tz, Rx Ry Rz angles) as motions under
// network.motion_model: "free" returns them unchanged; "vehicle" replaces tx and ty by the
// vehicle model's, tx = tz (direction_x + vehicle_lateral yaw), ty = tz direction_y.
torch::Tensor ApplyMotionModel(const NetworkOptions& network, const torch::Tensor& poses);

class PoseNetImpl : public torch::nn::Module {
 public:
  PoseNetImpl(const NetworkOptions& options, int frames);
  // frames: [B, F, 3, H, W] in [-1, 1]; `state` continues the LSTM (undefined: zeros).
  // "idvo" accepts any F >= 2 (a sequence of pairs); "sfmlearner" exactly frames().
  PoseOutput forward(const torch::Tensor& frames, const LstmState& state = {});
  int frames() const { return frames_; }
  // "idvo" in two halves, for readouts whose windows share pairs (cold snippets overlap by all
  // but one pair): the encoder's pooled features of every adjacent pair [B, F-1, D], and the
  // recurrence and head on such features [B, P, D] (poses and state as forward(), no masks).
  // FromPairFeatures(PairFeatures(frames), state) gives forward(frames, state)'s poses.
  torch::Tensor PairFeatures(const torch::Tensor& frames);
  PoseOutput FromPairFeatures(const torch::Tensor& features, const LstmState& state = {});

 private:
  torch::Tensor Encode(const torch::Tensor& input, std::vector<torch::Tensor>* skips);
  torch::Tensor PairInput(const torch::Tensor& frames) const;  // [B * (F-1), 6, H, W]
  torch::Tensor Pool(const torch::Tensor& features) const;     // [B * P, D] (or the map)
  static torch::Tensor SplitPairs(const torch::Tensor& pooled, int64_t batch, int64_t pairs);
  // The head's [..., 6] outputs times translation_scale (x, y, z) and rotation_scale (angles).
  torch::Tensor ScaleOutputs(const torch::Tensor& raw) const;
  std::vector<torch::Tensor> DecodeMasks(const std::vector<torch::Tensor>& skips,
                                         const torch::Tensor& input);

  NetworkOptions options_;
  int frames_ = 0;
  std::vector<torch::nn::Sequential> conv_;  // 5 ("idvo") or 7 ("sfmlearner") convolutions
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Sequential pointwise_{nullptr};  // --no-rcnn
  torch::nn::Linear head_{nullptr};           // "idvo": hidden -> 6
  torch::nn::Conv2d pose_conv_{nullptr};      // "sfmlearner": conv7 -> 6 (F-1)
  std::vector<UpConv> upconv_;
  std::vector<torch::nn::Conv2d> mask_conv_;
};
TORCH_MODULE(PoseNet);

// Parameters of a module (for reports and tests).
int64_t CountParameters(const torch::nn::Module& module);

}  // namespace idvo::model
