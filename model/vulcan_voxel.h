#pragma once
/// @file The VulcanVoxel network (paper §3.2, DESIGN.md §5): a lean 3D U-Net.
///
/// Input [N, 6, 32, 32, 32] floats, channels [O_occupy, O_object, O_blade,
/// M_occupy, M_object, M_blade] in [x][y][z] order (core/voxel_grid.h); output
/// [N, 3, 32, 32, 32] logits for (occupy, object, blade).
///
/// Encoder: four blocks, each one 3x3x3 stride-2 convolution + ReLU,
/// 6->32->64->128->256 channels, 32^3 -> 16^3 -> 8^3 -> 4^3 -> 2^3 (bottleneck).
/// Decoder (mirrored): per level a 2x2x2 stride-2 transposed convolution to the
/// skip's channel count, the skip added, ReLU, a 3x3x3 convolution + ReLU
/// (256->128 at 4^3, 128->64 at 8^3, 64->32 at 16^3); at 32^3 a transposed
/// convolution 32->16, the 6 input channels concatenated, and two 1x1x1
/// convolutions 22->16 (ReLU) -> 3.
///
/// Two numerically equivalent execution paths share the same parameters:
/// kReference calls at::conv3d / at::conv_transpose3d (the straightforward
/// torch path, what torch::nn::Conv3d / ConvTranspose3d call); kOneDnn calls
/// oneDNN directly (at::mkldnn_convolution, whose autograd backward is oneDNN
/// too) and runs each 2x2x2 stride-2 transposed convolution as one matrix
/// product (kernel = stride, so outputs do not overlap). On the 2-core dev
/// machine, with the heap kept (model/heap.h), kOneDnn measured faster at
/// batch 1 (forward ~6.5 vs ~13 ms) and kReference faster for batch-32
/// training (~56 vs ~50 samples/s; bench/model_bench, docs/model.md), so
/// Predictor uses kOneDnn and Train kReference. On CUDA tensors both paths
/// use at::conv3d. bf16 training steps (model/precision.h) take kOneDnn, whose
/// convolutions are then at::conv3d (autocast casts those, not
/// at::mkldnn_convolution) and whose matrix-product transposed convolutions
/// run in bfloat16.
///
/// Tested in tests/model/network_test.cc and overfit_test.cc.

#include <cstdint>
#include <string>

#include <torch/torch.h>

namespace stowsim::model {

enum class ConvPath { kReference, kOneDnn };

class VulcanVoxelImpl : public torch::nn::Module {
 public:
  /// Weights He-uniform from core Rng(seed) (no torch global generator), biases 0.
  explicit VulcanVoxelImpl(uint64_t seed = 0);

  /// Logits [N, 3, 32, 32, 32] for an input [N, 6, 32, 32, 32].
  torch::Tensor forward(const torch::Tensor& x, ConvPath path = ConvPath::kReference);

  /// The architecture descriptor stored in checkpoints; a checkpoint whose
  /// descriptor differs is refused.
  static std::string Descriptor();

 private:
  struct Conv {
    torch::Tensor w, b;
  };
  Conv enc_[4], up_[4], dec_[3], head1_, head2_;
};
TORCH_MODULE(VulcanVoxel);

}  // namespace stowsim::model
