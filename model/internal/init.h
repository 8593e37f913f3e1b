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
/// rank >= 2 He-uniform (as VulcanVoxel's) with fan_in = numel / size(0),
/// except the FiLM layers' (parameter names containing "affine."), which start
/// at zero so that every FiLM begins as the identity (without it the products
/// of five FiLMs blew the first losses up to 1e5; with libtorch's smaller
/// default bound instead, the RGB encoder's output shrank by 6 per layer and
/// the condition carried almost nothing); rank-1 tensors (biases) zero.
/// Deterministic for a seed.
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace stowsim::model::internal
