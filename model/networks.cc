#include "model/networks.h"

#include <algorithm>
#include <string>

namespace idvo::model {

namespace F = torch::nn::functional;

namespace {

int Channels(int paper, int divisor, int minimum = 2) { return std::max(minimum, paper / divisor); }

// Reduced widths keep at least this many channels in DispNet's decoder: with 4 (--size cpu) or
// 2 (tiny) channels at the finest levels, their ReLUs die early and the finest disparities
// stay flat while the coarse ones learn (measured: the full-size map 95 % within 25 % of its
// mean after 400 iterations with the true poses).
constexpr int kMinDecoderChannels = 16;
// DispNet's disparity head: kMaxDisparity * sigmoid + kMinDisparity, as SfMLearner's DispNetS
// (models/DispNetS.py: `self.alpha * sigmoid(x) + self.beta`, alpha = 10, beta = 0.01), so
// depth stays in [1/10.01, 100] in the network's units.
constexpr double kMaxDisparity = 10.0;
constexpr double kMinDisparity = 0.01;
// The pose encoder likewise: its first layers had 4 and 8 channels at --size cpu.
constexpr int kMinPoseChannels = 16;

// He initialisation (fan-in, ReLU gain) and zero biases for the pose encoder: the
// activations of a ReLU stack keep their variance from layer to layer, where LibTorch's
// default (kaiming-uniform, a = sqrt(5)) loses about a factor 6 per layer. (What kept the pose
// network from learning motion was the sampler, see dataset::SamplerOptions::lanes; this
// only keeps five layers from starting with a vanishing signal.)
void HeInit(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& child : module.modules(/*include_self=*/true)) {
    if (auto* conv = child->as<torch::nn::Conv2dImpl>()) {
      torch::nn::init::kaiming_normal_(conv->weight, 0.0, torch::kFanIn, torch::kReLU);
      if (conv->bias.defined()) conv->bias.zero_();
    }
  }
}

torch::nn::Conv2d Conv(int in, int out, int kernel, int stride) {
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding((kernel - 1) / 2));
}

torch::nn::Sequential ConvRelu(int in, int out, int kernel, int stride) {
  return torch::nn::Sequential(Conv(in, out, kernel, stride),
                               torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)));
}

// ConvRelu with a group normalisation between the two (8 groups, fewer when the channels do not
// divide).
torch::nn::Sequential ConvNormRelu(int in, int out, int kernel, int stride) {
  int groups = 8;
  while (out % groups != 0) groups /= 2;
  return torch::nn::Sequential(Conv(in, out, kernel, stride),
                               torch::nn::GroupNorm(torch::nn::GroupNormOptions(groups, out)),
                               torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)));
}

// SfMLearner's `downsample_conv`: a stride-2 convolution, then a stride-1 one.
torch::nn::Sequential DownsamplePair(int in, int out, int kernel) {
  return torch::nn::Sequential(
      Conv(in, out, kernel, 2), torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)),
      Conv(out, out, kernel, 1), torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)));
}

// Crops `x` to the spatial size of `like` (up-convolutions overshoot odd sizes).
torch::Tensor CropLike(const torch::Tensor& x, const torch::Tensor& like) {
  if (x.size(2) == like.size(2) && x.size(3) == like.size(3)) return x;
  return x.slice(2, 0, like.size(2)).slice(3, 0, like.size(3));
}

torch::Tensor Upsample2(const torch::Tensor& x) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .scale_factor(std::vector<double>{2.0, 2.0})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

}  // namespace

// ---- Up-convolution ----

torch::Tensor SubPixelTransposedConv(const torch::Tensor& x, const torch::Tensor& weight,
                                     const torch::Tensor& bias) {
  // Output row 2i takes kernel row 1 at input row i; row 2i+1 takes kernel row 2 at i and
  // kernel row 0 at i+1 (likewise for columns). Each parity is one small convolution.
  const torch::Tensor w = weight.transpose(0, 1);  // [O, C, 3, 3], a convolution's layout
  const auto device = x.device();
  const torch::Tensor even = torch::tensor({1}, torch::kLong).to(device);
  const torch::Tensor odd = torch::tensor({2, 0}, torch::kLong).to(device);
  auto taps = [&](const torch::Tensor& rows, const torch::Tensor& cols) {
    return w.index_select(2, rows).index_select(3, cols);
  };
  const int64_t h = x.size(2), wd = x.size(3);
  const torch::Tensor padded = F::pad(x, F::PadFuncOptions({0, 1, 0, 1}));
  const auto options = F::Conv2dFuncOptions().bias(bias);
  const torch::Tensor y00 = F::conv2d(x, taps(even, even), options);
  const torch::Tensor y01 = F::conv2d(padded.slice(2, 0, h), taps(even, odd), options);
  const torch::Tensor y10 = F::conv2d(padded.slice(3, 0, wd), taps(odd, even), options);
  const torch::Tensor y11 = F::conv2d(padded, taps(odd, odd), options);
  // [N, O, h, 2, w, 2] -> [N, O, 2h, 2w]
  const torch::Tensor rows =
      torch::stack({torch::stack({y00, y01}, 4), torch::stack({y10, y11}, 4)}, 3);
  return rows.reshape({x.size(0), weight.size(1), 2 * h, 2 * wd});
}

UpConvImpl::UpConvImpl(int in, int out) {
  conv = register_module(
      "conv",
      torch::nn::ConvTranspose2d(
          torch::nn::ConvTranspose2dOptions(in, out, 3).stride(2).padding(1).output_padding(1)));
}

torch::Tensor UpConvImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = SubPixelTransposedConv(x, conv->weight, conv->bias)
                        .contiguous(torch::MemoryFormat::ChannelsLast);
  return y.relu_();
}

// ---- DispNet ----

DispNetImpl::DispNetImpl(const NetworkOptions& o) {
  const int d = o.width_divisor;
  const int paper_conv[7] = {32, 64, 128, 256, 512, 512, 512};
  const int kernel[7] = {7, 5, 3, 3, 3, 3, 3};
  const int paper_up[7] = {512, 512, 256, 128, 64, 32, 16};
  int c[7];
  int u[7];
  for (int i = 0; i < 7; ++i) {
    c[i] = Channels(paper_conv[i], d);
    u[i] = Channels(paper_up[i], d, kMinDecoderChannels);
  }
  for (int i = 0; i < 7; ++i) {
    down_.push_back(register_module("conv" + std::to_string(i + 1),
                                    DownsamplePair(i == 0 ? 3 : c[i - 1], c[i], kernel[i])));
  }
  // up_[0] is upconv7 ... up_[6] upconv1; iconv_ likewise.
  for (int i = 0; i < 7; ++i) {
    const int level = 7 - i;
    up_.push_back(
        register_module("upconv" + std::to_string(level), UpConv(i == 0 ? c[6] : u[i - 1], u[i])));
    // iconv7..4 take the skip of conv6..conv3; iconv3..1 also the upsampled disparity.
    int in = u[i];
    if (level >= 2) in += c[level - 2];
    if (level <= 3) in += 1;
    iconv_.push_back(register_module("iconv" + std::to_string(level), ConvRelu(in, u[i], 3, 1)));
  }
  for (int i = 3; i < 7; ++i) {
    predict_.push_back(
        register_module("predict_disp" + std::to_string(7 - i), Conv(u[i], 1, 3, 1)));
  }
}

std::vector<torch::Tensor> DispNetImpl::forward(const torch::Tensor& input) {
  // Channels-last activations: oneDNN's CPU convolutions with few or odd channel counts (the
  // full-size iconv1, the skips concatenated with a disparity) run 2-4x faster in NHWC.
  const torch::Tensor images = input.contiguous(torch::MemoryFormat::ChannelsLast);
  std::vector<torch::Tensor> conv;  // conv1 .. conv7 outputs
  torch::Tensor x = images;
  for (auto& layer : down_) {
    x = layer->forward(x);
    conv.push_back(x);
  }
  auto disparity = [&](int index, const torch::Tensor& features) {
    return kMaxDisparity * torch::sigmoid(predict_[index]->forward(features)) + kMinDisparity;
  };
  std::vector<torch::Tensor> disparities;  // coarsest first while building
  torch::Tensor previous = conv[6];
  torch::Tensor disp;
  for (int i = 0; i < 7; ++i) {
    const int level = 7 - i;
    const torch::Tensor& like = level >= 2 ? conv[level - 2] : images;
    torch::Tensor up = CropLike(up_[i]->forward(previous), like);
    std::vector<torch::Tensor> parts = {up};
    if (level >= 2) parts.push_back(like);
    if (level <= 3) parts.push_back(CropLike(Upsample2(disp), like));
    previous = iconv_[i]->forward(torch::cat(parts, 1));
    if (level <= 4) {
      disp = disparity(i - 3, previous);
      disparities.push_back(disp);
    }
  }
  std::reverse(disparities.begin(), disparities.end());
  return disparities;
}

// ---- Pose network ----

PoseNetImpl::PoseNetImpl(const NetworkOptions& o, int frames) : options_(o), frames_(frames) {
  const int d = o.pose_width_divisor > 0 ? o.pose_width_divisor : o.width_divisor;
  const bool snippet = o.pose_net == PoseNetMode::kSfmLearner;
  const int paper_conv[7] = {16, 32, 64, 128, 256, 256, 256};
  const int kernel[7] = {7, 5, 3, 3, 3, 3, 3};
  int c[7];
  for (int i = 0; i < 7; ++i) c[i] = Channels(paper_conv[i], d, kMinPoseChannels);
  const int input_channels = snippet ? 3 * frames : 6;
  const int convs = snippet ? 7 : 5;
  for (int i = 0; i < convs; ++i) {
    const int cin = i == 0 ? input_channels : c[i - 1];
    conv_.push_back(
        register_module("conv" + std::to_string(i + 1), o.pose_norm == PoseNorm::kGroup
                                                            ? ConvNormRelu(cin, c[i], kernel[i], 2)
                                                            : ConvRelu(cin, c[i], kernel[i], 2)));
  }
  for (auto& layer : conv_) HeInit(*layer);
  const int pairs = frames - 1;
  if (snippet) {
    pose_conv_ = register_module("pose_pred",
                                 torch::nn::Conv2d(torch::nn::Conv2dOptions(c[6], 6 * pairs, 1)));
  } else if (o.rcnn) {
    const int input = c[4] * o.pool_rows * o.pool_cols;
    lstm_ = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(input, o.lstm_hidden)
                                                        .num_layers(o.lstm_layers)
                                                        .batch_first(true)));
    head_ = register_module("pose_head", torch::nn::Linear(o.lstm_hidden, 6));
  } else {
    pointwise_ = register_module(
        "pointwise",
        torch::nn::Sequential(
            torch::nn::Conv2d(torch::nn::Conv2dOptions(c[4], o.lstm_hidden, 1)),
            torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)),
            torch::nn::Conv2d(torch::nn::Conv2dOptions(o.lstm_hidden, o.lstm_hidden, 1)),
            torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true))));
    head_ = register_module("pose_head", torch::nn::Linear(o.lstm_hidden, 6));
  }
  if (head_ && o.init_forward != 0.0) {
    // Outputs are translation_scale x the head: its bias starts the pairs at prev_from_curr =
    // a forward motion of init_forward along (direction_x, direction_y, 1) (z
    // forward), and no rotation.
    torch::NoGradGuard no_grad;
    head_->bias.zero_();
    head_->bias[0] = o.init_forward * o.direction_x / o.translation_scale;
    head_->bias[1] = o.init_forward * o.direction_y / o.translation_scale;
    head_->bias[2] = o.init_forward / o.translation_scale;
  }
  if (o.explainability) {
    const int paper_up[5] = {256, 128, 64, 32, 16};
    int u[5];
    for (int i = 0; i < 5; ++i) u[i] = Channels(paper_up[i], d);
    for (int i = 0; i < 5; ++i) {
      upconv_.push_back(register_module("upconv" + std::to_string(5 - i),
                                        UpConv(i == 0 ? c[4] : u[i - 1], u[i])));
    }
    const int per_input = snippet ? pairs : 2;
    for (int i = 1; i < 5; ++i) {
      mask_conv_.push_back(
          register_module("predict_mask" + std::to_string(5 - i), Conv(u[i], per_input, 3, 1)));
    }
  }
}

torch::Tensor PoseNetImpl::Encode(const torch::Tensor& input, std::vector<torch::Tensor>* skips) {
  torch::Tensor x = input.contiguous(torch::MemoryFormat::ChannelsLast);  // see DispNet
  for (auto& layer : conv_) {
    x = layer->forward(x);
    if (skips != nullptr) skips->push_back(x);
  }
  return x;
}

torch::Tensor PoseNetImpl::ScaleOutputs(const torch::Tensor& raw) const {
  const double t = options_.translation_scale, r = options_.rotation_scale;
  if (t == r) return t * raw;  // SfMLearner's 0.01 for both
  return raw * torch::tensor({t, t, t, r, r, r}, raw.options().requires_grad(false));
}

torch::Tensor ApplyMotionModel(const NetworkOptions& network, const torch::Tensor& p) {
  if (network.motion_model != MotionModel::kVehicle) return p;
  const torch::Tensor tz = p.select(-1, 2), yaw = p.select(-1, 4);
  const torch::Tensor tx = tz * (network.direction_x + network.vehicle_lateral * yaw);
  const torch::Tensor ty = tz * network.direction_y;
  return torch::stack({tx, ty, tz, p.select(-1, 3), yaw, p.select(-1, 5)}, -1);
}

std::vector<torch::Tensor> PoseNetImpl::DecodeMasks(const std::vector<torch::Tensor>& skips,
                                                    const torch::Tensor& input) {
  // upconv5 from conv5, cropped like conv4; upconv4 like conv3 (1/8: mask4) ... upconv1
  // like the input (full size: mask1).
  std::vector<torch::Tensor> masks;
  torch::Tensor x = skips[4];
  for (int i = 0; i < 5; ++i) {
    const torch::Tensor& like = i < 4 ? skips[3 - i] : input;
    x = CropLike(upconv_[i]->forward(x), like);
    if (i >= 1) masks.push_back(torch::sigmoid(mask_conv_[i - 1]->forward(x)));
  }
  std::reverse(masks.begin(), masks.end());
  return masks;
}

PoseOutput PoseNetImpl::forward(const torch::Tensor& frames, const LstmState& state) {
  const int64_t batch = frames.size(0);
  const int64_t count = frames.size(1);
  // The RCNN takes any number of pairs (inference runs whole sequences in chunks); the
  // snippet network's first convolution fixes its frame count.
  TORCH_CHECK(count >= 2 && (options_.pose_net != PoseNetMode::kSfmLearner || count == frames_),
              "pose network built for ", frames_, " frames, given ", count);
  const int64_t pairs = count - 1;
  PoseOutput out;
  std::vector<torch::Tensor> skips;
  torch::Tensor input;
  if (options_.pose_net == PoseNetMode::kSfmLearner) {
    // The target (middle frame) first, then the sources in order, stacked on channels.
    const int64_t target = count / 2;
    std::vector<torch::Tensor> parts = {frames.select(1, target)};
    for (int64_t i = 0; i < count; ++i)
      if (i != target) parts.push_back(frames.select(1, i));
    input = torch::cat(parts, 1);
    const torch::Tensor features = Encode(input, &skips);
    out.poses = ScaleOutputs(pose_conv_->forward(features).mean({2, 3}).view({batch, pairs, 6}));
  } else {
    // Every adjacent pair through the shared encoder at once: [B * P, 6, H, W].
    input = PairInput(frames);
    const PoseOutput recurrent =
        FromPairFeatures(SplitPairs(Pool(Encode(input, &skips)), batch, pairs), state);
    out.poses = recurrent.poses;
    out.state = recurrent.state;
  }
  if (options_.explainability) {
    for (torch::Tensor& m : DecodeMasks(skips, input)) {
      // idvo: [B * P, 2, h, w] -> [B, 2 P, h, w]; sfmlearner: already [B, P, h, w].
      out.masks.push_back(m.reshape({batch, -1, m.size(2), m.size(3)}));
    }
  }
  return out;
}

torch::Tensor PoseNetImpl::PairInput(const torch::Tensor& frames) const {
  const int64_t pairs = frames.size(1) - 1;
  return torch::cat({frames.slice(1, 0, pairs), frames.slice(1, 1, pairs + 1)}, 2).flatten(0, 1);
}

torch::Tensor PoseNetImpl::Pool(const torch::Tensor& features) const {
  const torch::Tensor pooled = F::adaptive_avg_pool2d(
      features, F::AdaptiveAvgPool2dFuncOptions({options_.pool_rows, options_.pool_cols}));
  // --no-rcnn keeps the pooled map for its pointwise convolutions; the LSTM reads it flat.
  return options_.rcnn ? pooled.flatten(1) : pooled;
}

torch::Tensor PoseNetImpl::PairFeatures(const torch::Tensor& frames) {
  TORCH_CHECK(options_.pose_net == PoseNetMode::kIdvo && frames.size(1) >= 2,
              "pair features need the pairwise pose network and two frames");
  return SplitPairs(Pool(Encode(PairInput(frames), nullptr)), frames.size(0), frames.size(1) - 1);
}

torch::Tensor PoseNetImpl::SplitPairs(const torch::Tensor& pooled, int64_t batch, int64_t pairs) {
  std::vector<int64_t> shape = {batch, pairs};
  for (int64_t d = 1; d < pooled.dim(); ++d) shape.push_back(pooled.size(d));
  return pooled.view(shape);
}

PoseOutput PoseNetImpl::FromPairFeatures(const torch::Tensor& features, const LstmState& state) {
  const int64_t batch = features.size(0), pairs = features.size(1);
  PoseOutput out;
  torch::Tensor hidden;
  if (options_.rcnn) {
    const torch::Tensor sequence = features.reshape({batch, pairs, -1});
    auto result = state.defined() ? lstm_->forward(sequence, std::make_tuple(state.h, state.c))
                                  : lstm_->forward(sequence);
    hidden = std::get<0>(result);
    out.state.h = std::get<0>(std::get<1>(result));
    out.state.c = std::get<1>(std::get<1>(result));
  } else {
    hidden = pointwise_->forward(features.flatten(0, 1)).mean({2, 3}).view({batch, pairs, -1});
  }
  out.poses = ApplyMotionModel(options_, ScaleOutputs(head_->forward(hidden)));
  return out;
}

int64_t CountParameters(const torch::nn::Module& module) {
  int64_t total = 0;
  for (const auto& p : module.parameters()) total += p.numel();
  return total;
}

}  // namespace idvo::model
