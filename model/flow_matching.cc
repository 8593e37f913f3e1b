#include "model/flow_matching.h"

#include <cmath>
#include <stdexcept>

namespace stowsim::model {

torch::Tensor GaussianNoise(const std::vector<int64_t>& shape, Rng* rng) {
  torch::Tensor out = torch::empty(shape, torch::kFloat32);
  float* data = out.data_ptr<float>();
  const int64_t n = out.numel();
  for (int64_t i = 0; i < n; ++i) data[i] = static_cast<float>(rng->Normal());
  return out;
}

FlowPair DrawFlowPair(const torch::Tensor& x1, Rng* rng, int64_t first_row, int64_t global_rows) {
  const int64_t n = x1.size(0);
  const int64_t total = global_rows > 0 ? global_rows : n;
  if (first_row < 0 || first_row + n > total) {
    throw std::invalid_argument("DrawFlowPair: rows outside the global batch");
  }
  std::vector<int64_t> shape(x1.sizes().begin(), x1.sizes().end());
  shape[0] = total;
  const torch::Tensor x0 =
      GaussianNoise(shape, rng).slice(0, first_row, first_row + n).to(x1.device());
  torch::Tensor t = torch::empty({total}, torch::kFloat32);
  for (int64_t i = 0; i < total; ++i) t[i] = static_cast<float>(rng->Uniform());
  t = t.slice(0, first_row, first_row + n).to(x1.device());
  std::vector<int64_t> view(x1.dim(), 1);
  view[0] = n;
  const torch::Tensor tv = t.view(view);
  return {(1 - tv) * x0 + tv * x1, t, x1 - x0};
}

torch::Tensor IntegrateEuler(const VelocityField& v, torch::Tensor x0, int steps) {
  if (steps < 1) throw std::invalid_argument("IntegrateEuler: steps must be >= 1");
  torch::Tensor x = std::move(x0);
  const double dt = 1.0 / steps;
  for (int s = 0; s < steps; ++s) {
    const torch::Tensor t = torch::full({x.size(0)}, static_cast<float>(s * dt),
                                        torch::TensorOptions().device(x.device()));
    x = x + dt * v(x, t);
  }
  return x;
}

std::vector<double> KernelDensityScores(const torch::Tensor& samples, double bandwidth) {
  const torch::Tensor s = samples.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor d2 = torch::cdist(s, s).pow(2);
  const torch::Tensor k = torch::exp(-d2 / (2 * bandwidth * bandwidth)).mean(1);
  std::vector<double> out(static_cast<size_t>(k.size(0)));
  for (size_t i = 0; i < out.size(); ++i) out[i] = k[static_cast<int64_t>(i)].item<double>();
  return out;
}

}  // namespace stowsim::model
