#pragma once
/// @file The small network of the checkpoint fuzz target and of its seeds
/// (tests/fuzz/make_corpus.cc): two layers, a few hundred bytes of weights.

#include <torch/torch.h>

namespace stowsim::fuzz {

/// The architecture descriptor its checkpoints store.
inline constexpr char kTinyNet[] = "FuzzTinyNet/v1";

struct TinyNetImpl : torch::nn::Module {
  TinyNetImpl() {
    register_module("conv", torch::nn::Conv3d(torch::nn::Conv3dOptions(2, 3, 3)));
    register_module("norm", torch::nn::BatchNorm3d(3));
  }
};
TORCH_MODULE(TinyNet);

}  // namespace stowsim::fuzz
