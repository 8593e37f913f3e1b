#pragma once
/// @file Seeded weight initialisation: every network of model/ starts from a
/// core Rng, never from libtorch's global generator.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "core/rng.h"

namespace stowsim::model::internal {

/// He-uniform weights of `shape`, bound sqrt(6 / fan_in), drawn from `rng` in
/// row-major order.
torch::Tensor HeUniform(Rng* rng, const std::vector<int64_t>& shape, int64_t fan_in);

/// Refills every parameter of `module` (in named_parameters order): tensors of
/// rank >= 2 uniform in +-1/sqrt(fan_in) with fan_in = numel / size(0) (the
/// bound of libtorch's own default for Linear and Conv, which keeps the FiLM
/// products of the flow networks near 1 at the start, where He's bound blew
/// the first losses up to 1e5), rank-1 tensors (biases) zero. Deterministic
/// for a seed.
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace stowsim::model::internal
