#pragma once
/// @file The networks of the four flow-matching baselines (paper §4
/// "Methods"; docs/baselines.md): observation encoders, the pose velocity
/// U-Net and the voxel velocity U-Net, all conditioned by FiLM.
///
/// FiLM (Perez et al., AAAI 2018): a layer's features h become
/// h * (1 + gamma(c)) + beta(c), gamma and beta linear in the condition c. The
/// condition is the encoded observation plus an MLP of the sinusoidal
/// embedding of the flow time t.
///
/// Encoders (each to kConditionDims features):
///  - RgbEncoder: [N, 3, 128, 128] -> five 3x3 stride-2 convolutions + ReLU,
///    3->32->64->128->128->128 channels, 128^2 -> 4^2, flattened, linear;
///  - PointEncoder: [N, P, 3] -> PointNet (shared per-point MLP 3->64->128->256
///    with ReLU, max over points), linear;
///  - VoxelEncoder: [N, 6, 32, 32, 32] -> four 3x3x3 stride-2 convolutions +
///    ReLU, 6->32->64->128->128, 32^3 -> 2^3, flattened, linear.
/// Velocity networks:
///  - PoseVelocityNet: x [N, kPoseDims] -> an MLP U-Net 10->256->128->64->128->256
///    with additive skips, FiLM + SiLU after every hidden layer, linear to 10;
///  - VoxelVelocityNet: x_t [N, 1, 32^3] concatenated with the masked
///    observation [N, 6, 32^3] -> a 3D U-Net (VulcanVoxel's layout at half
///    width: 7->16->32->64->128, up-sampling with additive skips, FiLM + ReLU
///    after every block), the 7 input channels concatenated at 32^3, two
///    1x1x1 convolutions 23->16->1: the velocity of the blade channel.
/// Weights from core Rng (model/internal/init.h).
///
/// Tested in tests/model/method_test.cc and flow_matching_test.cc.

#include <cstdint>

#include <torch/torch.h>

#include "model/vulcan_voxel.h"

namespace stowsim::model {

constexpr int kConditionDims = 256;
constexpr int kTimeDims = 64;

/// Sinusoidal embedding [N, dims] of t [N] in [0, 1]: sin and cos of
/// 1000 t / 10000^(2i/dims)-style frequencies (Vaswani et al.), dims even.
torch::Tensor TimeEmbedding(const torch::Tensor& t, int dims = kTimeDims);

/// h * (1 + gamma(c)) + beta(c) for features h [N, F, ...] and condition c [N, C].
class FilmImpl : public torch::nn::Module {
 public:
  FilmImpl(int64_t condition, int64_t features);
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& c);

 private:
  torch::nn::Linear affine_{nullptr};
};
TORCH_MODULE(Film);

class RgbEncoderImpl : public torch::nn::Module {
 public:
  RgbEncoderImpl();
  torch::Tensor forward(const torch::Tensor& rgb);

 private:
  torch::nn::Sequential convs_{nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(RgbEncoder);

class PointEncoderImpl : public torch::nn::Module {
 public:
  PointEncoderImpl();
  torch::Tensor forward(const torch::Tensor& points);

 private:
  torch::nn::Sequential mlp_{nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(PointEncoder);

class VoxelEncoderImpl : public torch::nn::Module {
 public:
  VoxelEncoderImpl();
  /// `path` as VulcanVoxel's (model/vulcan_voxel.h): the same numbers either way.
  torch::Tensor forward(const torch::Tensor& voxels, ConvPath path = ConvPath::kReference);

 private:
  torch::nn::Conv3d convs_[4] = {nullptr, nullptr, nullptr, nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(VoxelEncoder);

/// The condition c [N, kConditionDims]: observation features plus an MLP of
/// the time embedding.
class TimeConditionImpl : public torch::nn::Module {
 public:
  TimeConditionImpl();
  torch::Tensor forward(const torch::Tensor& observation, const torch::Tensor& t);

 private:
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(TimeCondition);

class PoseVelocityNetImpl : public torch::nn::Module {
 public:
  PoseVelocityNetImpl();
  /// v [N, kPoseDims] for x [N, kPoseDims], t [N] and observation features
  /// [N, kConditionDims]; t and the features may also have one row for all.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& t,
                        const torch::Tensor& observation);

 private:
  TimeCondition condition_{nullptr};
  torch::nn::Linear layers_[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  Film films_[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(PoseVelocityNet);

class VoxelVelocityNetImpl : public torch::nn::Module {
 public:
  VoxelVelocityNetImpl();
  /// v [N, 1, 32, 32, 32] for x_t [N, 1, 32^3], t [N], the masked observation
  /// [N, 6, 32^3] and its features [N, kConditionDims] (t and the features
  /// may also have one row for all).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& t,
                        const torch::Tensor& observation, const torch::Tensor& features,
                        ConvPath path = ConvPath::kReference);

 private:
  TimeCondition condition_{nullptr};
  torch::nn::Conv3d enc_[4] = {nullptr, nullptr, nullptr, nullptr};
  torch::nn::ConvTranspose3d up_[4] = {nullptr, nullptr, nullptr, nullptr};
  torch::nn::Conv3d dec_[3] = {nullptr, nullptr, nullptr};
  Film films_[7] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  torch::nn::Conv3d head1_{nullptr}, head2_{nullptr};
};
TORCH_MODULE(VoxelVelocityNet);

}  // namespace stowsim::model
