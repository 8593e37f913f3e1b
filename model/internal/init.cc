#include "model/internal/init.h"

#include <cmath>

namespace stowsim::model::internal {

torch::Tensor HeUniform(Rng* rng, const std::vector<int64_t>& shape, int64_t fan_in) {
  int64_t count = 1;
  for (int64_t s : shape) count *= s;
  std::vector<float> values(count);
  const double bound = std::sqrt(6.0 / fan_in);
  for (float& v : values) v = static_cast<float>(rng->Uniform(-bound, bound));
  return torch::from_blob(values.data(), shape, torch::kFloat32).clone();
}

void InitParameters(torch::nn::Module& module, uint64_t seed) {
  Rng rng(seed);
  torch::NoGradGuard no_grad;
  for (auto& item : module.named_parameters(true)) {
    torch::Tensor& p = item.value();
    if (p.dim() >= 2 && item.key().find("affine.") == std::string::npos) {
      std::vector<int64_t> shape(p.sizes().begin(), p.sizes().end());
      p.copy_(HeUniform(&rng, shape, p.numel() / p.size(0)));
    } else {
      p.zero_();
    }
  }
}

}  // namespace stowsim::model::internal
