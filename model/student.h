#pragma once
/// @file VV Distill (paper §3.4 "RGB Distillation", docs/distill.md): the
/// student f_S: RGB -> Ô_blade in [0, 1]^{32³}, distilled from VulcanVoxel.
///
///  - Image encoder: a CNN trained from scratch (no pretrained weights can be
///    had here, and a CNN's locality prior needs far less data than a ViT's
///    attention): the 128² crop -> 3x3 convolutions + ReLU, 3-24 (stride 2)
///    -48 (stride 2)-48-96 (stride 2)-96, 1x1 to 32: a 16 x 16 grid of patch
///    tokens of 32, one per 8 x 8 crop pixels (kPatchGrid).
///  - Geometric lifting (model/lifting.h): each cell of a 16³ volume over the
///    voxel box takes the token of the patch its ray passes through (a learned
///    "outside" token where the ray misses the crop), plus a 1x1x1 projection of
///    the cell's geometry features (ray depth, offset in the patch, position).
///  - 3D decoder: 3x3x3 convolutions + ReLU, the lifted 32 at 16³ down to 64
///    at 8³ (stride 2, then one more convolution), 2x2x2 transposed up to 16³
///    with an additive skip from the lifted volume, 32, transposed up to 32³ at
///    16, 1x1x1 to one logit per voxel. About 0.29 GMAC per scene (v1 had
///    0.47): the ≤ 10 ms budget of docs/distill.md.
/// Weights from core Rng (model/internal/init.h).

#include <torch/torch.h>

#include "model/vulcan_voxel.h"

namespace stowsim::model {

/// λ of the paper's distillation loss (the weight of the teacher's term).
constexpr double kTeacherWeight = 0.7;

class StudentNetImpl : public torch::nn::Module {
 public:
  StudentNetImpl();
  /// Blade logits [N, 1, 32, 32, 32] for rgb [N, 3, 128, 128] (model/batch.h),
  /// lift [N, kLiftCells] (int64 patch indices, kPatchCount = outside) and
  /// features [N, kLiftFeatures, 16, 16, 16] (model/lifting.h).
  torch::Tensor forward(const torch::Tensor& rgb, const torch::Tensor& lift,
                        const torch::Tensor& features, ConvPath path = ConvPath::kReference);

 private:
  static constexpr int kImageLayers = 6;
  torch::nn::Conv2d image_[kImageLayers] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  torch::Tensor outside_;
  torch::nn::Conv3d geometry_{nullptr};
  torch::nn::Conv3d conv_[3] = {nullptr, nullptr, nullptr};
  torch::nn::ConvTranspose3d up_[2] = {nullptr, nullptr};
  torch::nn::Conv3d head_{nullptr};
};
TORCH_MODULE(StudentNet);

/// The distillation loss λ·L(logits, teacher) + (1 - λ)·L(logits, truth),
/// L = VulcanVoxel's Focal + 3·Dice over the blade voxels (MaskedLoss of
/// model/loss.h with the one channel masked); logits, teacher (probabilities
/// in [0, 1]) and truth (0 or 1) [N, 1, 32³]. The teacher's soft target enters
/// the focal term as FocalLossMap writes it (log p_t = y log p + (1 - y)
/// log(1 - p), α_t = α y + (1 - α)(1 - y)) and the Dice term as soft overlap.
torch::Tensor DistillLoss(const torch::Tensor& logits, const torch::Tensor& teacher,
                          const torch::Tensor& truth, double lambda = kTeacherWeight);

}  // namespace stowsim::model
