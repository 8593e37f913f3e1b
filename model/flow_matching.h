#pragma once
/// @file Conditional flow matching (rectified flow, Liu et al. 2023; Lipman et
/// al. 2023) as the four baselines use it (paper §4 "Methods").
///
/// The path from noise x0 ~ N(0, I) to data x1 is the straight line
/// x_t = (1 - t) x0 + t x1, t in [0, 1]; its velocity is x1 - x0, which a
/// network v(x_t, t | observation) learns by mean squared error. Sampling
/// integrates dx/dt = v from t = 0 to 1 with Euler steps. Every draw comes
/// from a core Rng passed in (never libtorch's global generator), so training
/// and sampling repeat bit for bit.

#include <functional>
#include <vector>

#include <torch/torch.h>

#include "core/rng.h"

namespace stowsim::model {

/// A float32 tensor of `shape` with independent N(0, 1) entries from `rng`.
torch::Tensor GaussianNoise(const std::vector<int64_t>& shape, Rng* rng);

/// One training pair per row of x1 ([N, ...]): t [N] uniform in [0, 1),
/// x_t and the velocity target x1 - x0 (both like x1). With global_rows > 0,
/// x1 is rows [first_row, first_row + N) of a batch of global_rows: the noise
/// and times of the whole batch are drawn and those rows taken, so the ranks
/// of a data-parallel step together draw exactly what one process would.
struct FlowPair {
  torch::Tensor xt, t, velocity;
};
FlowPair DrawFlowPair(const torch::Tensor& x1, Rng* rng, int64_t first_row = 0,
                      int64_t global_rows = 0);

/// v(x, t) with x [N, ...] and t [N].
using VelocityField = std::function<torch::Tensor(const torch::Tensor& x, const torch::Tensor& t)>;

/// Euler integration of dx/dt = v(x, t) from t = 0 to 1 in `steps` equal
/// steps (t = 0, 1/steps, …, (steps-1)/steps at the step starts), from x0.
/// Throws std::invalid_argument for steps < 1.
torch::Tensor IntegrateEuler(const VelocityField& v, torch::Tensor x0, int steps);

/// A density score per row of `samples` [N, D]: the mean Gaussian kernel
/// exp(-|x_i - x_j|^2 / (2 h^2)) over all rows j (itself included), h =
/// `bandwidth`. The pose methods rank their samples by it (their "own score").
std::vector<double> KernelDensityScores(const torch::Tensor& samples, double bandwidth);

}  // namespace stowsim::model
