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
/// rank >= 2 He-uniform with fan_in = numel / size(0), rank-1 tensors (biases)
/// zero. Deterministic for a seed.
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace stowsim::model::internal
