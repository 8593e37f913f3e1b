#include "model/flow_nets.h"

#include <cmath>
#include <string>

#include "model/internal/conv_paths.h"
#include "model/pose_codec.h"

namespace stowsim::model {
namespace {

namespace nn = torch::nn;

nn::Conv2d Conv2(int64_t in, int64_t out) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(2).padding(1));
}
nn::Conv3d Conv3(int64_t in, int64_t out, int64_t k, int64_t stride) {
  return nn::Conv3d(nn::Conv3dOptions(in, out, k).stride(stride).padding(k / 2));
}

/// Features [N, F, ...] in a FiLM layer's broadcast shape for c [N, 2F].
torch::Tensor Broadcast(const torch::Tensor& v, int64_t dims) {
  std::vector<int64_t> shape = {v.size(0), v.size(1)};
  for (int64_t i = 2; i < dims; ++i) shape.push_back(1);
  return v.view(shape);
}

constexpr int64_t kPoseWidths[5] = {256, 128, 64, 128, 256};
constexpr int64_t kVoxelWidths[5] = {7, 16, 32, 64, 128};

}  // namespace

torch::Tensor TimeEmbedding(const torch::Tensor& t, int dims) {
  const int64_t half = dims / 2;
  const torch::Tensor i = torch::arange(half, torch::TensorOptions().device(t.device()));
  const torch::Tensor freq = torch::exp(-std::log(10000.0) * i.to(torch::kFloat32) / half);
  const torch::Tensor arg = 1000.0 * t.view({-1, 1}) * freq.view({1, -1});
  return torch::cat({torch::sin(arg), torch::cos(arg)}, 1);
}

FilmImpl::FilmImpl(int64_t condition, int64_t features)
    : affine_(register_module("affine", nn::Linear(condition, 2 * features))) {}

torch::Tensor FilmImpl::forward(const torch::Tensor& h, const torch::Tensor& c) {
  const std::vector<torch::Tensor> gb = affine_(c).chunk(2, 1);
  return h * (1 + Broadcast(gb[0], h.dim())) + Broadcast(gb[1], h.dim());
}

RgbEncoderImpl::RgbEncoderImpl() {
  convs_ =
      register_module("convs", nn::Sequential(Conv2(3, 32), nn::ReLU(), Conv2(32, 64), nn::ReLU(),
                                              Conv2(64, 128), nn::ReLU(), Conv2(128, 128),
                                              nn::ReLU(), Conv2(128, 128), nn::ReLU()));
  out_ = register_module("out", nn::Linear(128 * 4 * 4, kConditionDims));
}

torch::Tensor RgbEncoderImpl::forward(const torch::Tensor& rgb) {
  return out_(convs_->forward(rgb).flatten(1));
}

PointEncoderImpl::PointEncoderImpl() {
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(3, 64), nn::ReLU(), nn::Linear(64, 128),
                                               nn::ReLU(), nn::Linear(128, 256), nn::ReLU()));
  out_ = register_module("out", nn::Linear(256, kConditionDims));
}

torch::Tensor PointEncoderImpl::forward(const torch::Tensor& points) {
  return out_(std::get<0>(mlp_->forward(points).max(1)));
}

VoxelEncoderImpl::VoxelEncoderImpl() {
  constexpr int64_t widths[5] = {6, 32, 64, 128, 128};
  for (int i = 0; i < 4; ++i) {
    convs_[i] = register_module("conv" + std::to_string(i), Conv3(widths[i], widths[i + 1], 3, 2));
  }
  out_ = register_module("out", nn::Linear(128 * 2 * 2 * 2, kConditionDims));
}

torch::Tensor VoxelEncoderImpl::forward(const torch::Tensor& voxels, ConvPath path) {
  torch::Tensor h = voxels;
  for (const nn::Conv3d& c : convs_) {
    h = torch::relu(internal::Conv3(h, c->weight, c->bias, 2, path));
  }
  return out_(h.flatten(1));
}

TimeConditionImpl::TimeConditionImpl() {
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(kTimeDims, kConditionDims), nn::SiLU(),
                                               nn::Linear(kConditionDims, kConditionDims)));
}

torch::Tensor TimeConditionImpl::forward(const torch::Tensor& observation, const torch::Tensor& t) {
  return observation + mlp_->forward(TimeEmbedding(t));
}

PoseVelocityNetImpl::PoseVelocityNetImpl() {
  condition_ = register_module("condition", TimeCondition());
  int64_t in = kPoseDims;
  for (int i = 0; i < 5; ++i) {
    layers_[i] = register_module("layer" + std::to_string(i), nn::Linear(in, kPoseWidths[i]));
    films_[i] = register_module("film" + std::to_string(i), Film(kConditionDims, kPoseWidths[i]));
    in = kPoseWidths[i];
  }
  out_ = register_module("out", nn::Linear(in, kPoseDims));
}

torch::Tensor PoseVelocityNetImpl::forward(const torch::Tensor& x, const torch::Tensor& t,
                                           const torch::Tensor& observation) {
  const torch::Tensor c = condition_(observation, t);
  auto block = [&](int i, const torch::Tensor& h) {
    return torch::silu(films_[i](layers_[i](h), c));
  };
  const torch::Tensor d0 = block(0, x);   // 256
  const torch::Tensor d1 = block(1, d0);  // 128
  const torch::Tensor d2 = block(2, d1);  // 64
  const torch::Tensor u1 = block(3, d2) + d1;
  const torch::Tensor u0 = block(4, u1) + d0;
  return out_(u0);
}

VoxelVelocityNetImpl::VoxelVelocityNetImpl() {
  condition_ = register_module("condition", TimeCondition());
  for (int i = 0; i < 4; ++i) {
    enc_[i] = register_module("enc" + std::to_string(i),
                              Conv3(kVoxelWidths[i], kVoxelWidths[i + 1], 3, 2));
    films_[i] =
        register_module("film" + std::to_string(i), Film(kConditionDims, kVoxelWidths[i + 1]));
  }
  for (int i = 0; i < 4; ++i) {
    const int64_t in = kVoxelWidths[4 - i], out = i == 3 ? 16 : kVoxelWidths[3 - i];
    up_[i] = register_module("up" + std::to_string(i),
                             nn::ConvTranspose3d(nn::ConvTranspose3dOptions(in, out, 2).stride(2)));
  }
  for (int i = 0; i < 3; ++i) {
    const int64_t w = kVoxelWidths[3 - i];
    dec_[i] = register_module("dec" + std::to_string(i), Conv3(w, w, 3, 1));
    films_[4 + i] = register_module("film" + std::to_string(4 + i), Film(kConditionDims, w));
  }
  head1_ = register_module("head1", Conv3(16 + kVoxelWidths[0], 16, 1, 1));
  head2_ = register_module("head2", Conv3(16, 1, 1, 1));
}

torch::Tensor VoxelVelocityNetImpl::forward(const torch::Tensor& x, const torch::Tensor& t,
                                            const torch::Tensor& observation,
                                            const torch::Tensor& features, ConvPath path) {
  auto conv = [&](const nn::Conv3d& c, const torch::Tensor& h, int stride) {
    return internal::Conv3(h, c->weight, c->bias, stride, path);
  };
  auto up = [&](const nn::ConvTranspose3d& u, const torch::Tensor& h) {
    return internal::Up2(h, u->weight, u->bias, path);
  };
  const torch::Tensor c = condition_(features, t);
  const torch::Tensor in = torch::cat({x, observation}, 1);
  torch::Tensor skips[4];
  torch::Tensor h = in;
  for (int i = 0; i < 4; ++i) {
    skips[i] = h;
    h = torch::relu(films_[i](conv(enc_[i], h, 2), c));
  }
  for (int i = 0; i < 3; ++i) {
    h = torch::relu(up(up_[i], h) + skips[3 - i]);
    h = torch::relu(films_[4 + i](conv(dec_[i], h, 1), c));
  }
  h = torch::cat({up(up_[3], h), in}, 1);
  return conv(head2_, torch::relu(conv(head1_, h, 1)), 1);
}

}  // namespace stowsim::model
