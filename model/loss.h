#pragma once
/// @file The VulcanVoxel loss (paper §3.2): Focal(α 0.85, γ 2) + 3 · Dice(ε 1),
/// over masked channels only.

#include <torch/torch.h>

namespace stowsim::model {

struct LossOptions {
  double alpha = 0.85, gamma = 2.0, dice_weight = 3.0, dice_eps = 1.0;
};

/// Per-voxel focal loss -α_t (1 - p_t)^γ log p_t with p = sigmoid(logits),
/// p_t = p where target = 1 else 1 - p, α_t = α where target = 1 else 1 - α.
/// Same shape as the inputs.
torch::Tensor FocalLossMap(const torch::Tensor& logits, const torch::Tensor& target,
                           const LossOptions& options = {});

/// Soft Dice loss 1 - (2 Σ p y + ε) / (Σ p + Σ y + ε) per (sample, channel),
/// summed over the voxel dimensions; logits and target are [N, C, ...], the
/// result is [N, C].
torch::Tensor DiceLoss(const torch::Tensor& logits, const torch::Tensor& target,
                       const LossOptions& options = {});

/// The training loss: mean focal loss over the voxels of masked channels plus
/// dice_weight · mean Dice loss over masked (sample, channel) pairs. logits and
/// target [N, 3, 32, 32, 32]; mask [N, 3] with 1 = masked. Unmasked channels
/// get exactly zero gradient. Returns a float32 scalar (0 if nothing is masked),
/// computed in float32 from logits of any floating type (model/precision.h).
torch::Tensor MaskedLoss(const torch::Tensor& logits, const torch::Tensor& target,
                         const torch::Tensor& mask, const LossOptions& options = {});

}  // namespace stowsim::model
