#include "model/loss.h"

namespace stowsim::model {

torch::Tensor FocalLossMap(const torch::Tensor& logits, const torch::Tensor& target,
                           const LossOptions& options) {
  const torch::Tensor log_p = torch::log_sigmoid(logits);
  const torch::Tensor log_q = torch::log_sigmoid(-logits);
  const torch::Tensor log_pt = target * log_p + (1 - target) * log_q;
  const torch::Tensor pt = torch::exp(log_pt);
  const torch::Tensor alpha_t = target * options.alpha + (1 - target) * (1 - options.alpha);
  return -alpha_t * torch::pow(1 - pt, options.gamma) * log_pt;
}

torch::Tensor DiceLoss(const torch::Tensor& logits, const torch::Tensor& target,
                       const LossOptions& options) {
  const torch::Tensor p = torch::sigmoid(logits).flatten(2);
  const torch::Tensor y = target.flatten(2);
  const torch::Tensor inter = (p * y).sum(2);
  return 1 - (2 * inter + options.dice_eps) / (p.sum(2) + y.sum(2) + options.dice_eps);
}

torch::Tensor MaskedLoss(const torch::Tensor& network_logits, const torch::Tensor& target,
                         const torch::Tensor& mask, const LossOptions& options) {
  // float32 whatever the network computed in (model/precision.h).
  const torch::Tensor logits = network_logits.to(torch::kFloat32);
  const int64_t voxels = logits[0][0].numel();
  const torch::Tensor m = mask.to(logits.dtype());
  const torch::Tensor masked = m.sum();
  const torch::Tensor denom = torch::clamp_min(masked, 1);
  const torch::Tensor m5 = m.view({m.size(0), m.size(1), 1, 1, 1});
  // Multiplying by the 0/1 mask makes the gradient of unmasked logits exactly 0.
  const torch::Tensor focal = (FocalLossMap(logits, target, options) * m5).sum() / (denom * voxels);
  const torch::Tensor dice = (DiceLoss(logits, target, options) * m).sum() / denom;
  return focal + options.dice_weight * dice;
}

}  // namespace stowsim::model
