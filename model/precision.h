#pragma once
/// @file The arithmetic a training step runs in (`stowsim train|distill --precision`,
/// docs/model.md "Precision").
///
/// fp32: everything float32 (the default). bf16: the forward pass runs under
/// libtorch's autocast with bfloat16 as its lower precision (CPU, or CUDA for a
/// CUDA device): the operations on autocast's lower-precision list
/// (convolutions, transposed convolutions, matrix products, linear layers)
/// take bfloat16 copies of their inputs and give bfloat16 outputs, everything
/// else runs in the precision of its inputs; the losses (model/loss.h and
/// every method's, model/method.cc) cast the network's output to float32
/// first. Weights, gradients and the Adam state stay float32, so a bf16 run's
/// checkpoint is an ordinary float32 one. Validation and inference run in
/// float32 whatever the training precision: the validation loss of a bf16
/// run measures the weights that `predict` will use.

#include <optional>
#include <string>

#include <torch/torch.h>

#include "model/method.h"
#include "model/vulcan_voxel.h"

namespace stowsim::model {

enum class Precision { kFloat32, kBFloat16 };

/// "fp32", "bf16".
const char* PrecisionName(Precision precision);
/// The precision named `name` (as PrecisionName); nullopt for any other name.
std::optional<Precision> ParsePrecision(const std::string& name);

/// The convolution path of a training step: `fp32_path` in float32; kOneDnn
/// in bf16, whose 2x2x2 transposed convolutions are matrix products, which
/// run in bfloat16 (at::conv_transpose3d runs the same slow kernel in either
/// precision), and whose convolutions are at::conv3d under autocast
/// (internal::DirectOneDnn).
ConvPath TrainingPath(Precision precision, ConvPath fp32_path);

/// The training loss of `batch` (on `device`) as a step in `precision` takes
/// it: method.Loss on TrainingPath(precision, fp32_path), inside an
/// AutocastScope. The trainer's steps, the bench and the tests all call this.
torch::Tensor TrainingLoss(MethodModel& method, const Batch& batch, Rng* noise, Precision precision,
                           ConvPath fp32_path, const torch::Device& device);

/// While it lives, bf16 autocast is on for `device`'s type (for kBFloat16;
/// kFloat32 changes nothing). It restores the previous autocast state and
/// clears autocast's cast cache when it ends. Not copyable; one thread.
class AutocastScope {
 public:
  AutocastScope(Precision precision, const torch::Device& device);
  ~AutocastScope();
  AutocastScope(const AutocastScope&) = delete;
  AutocastScope& operator=(const AutocastScope&) = delete;

 private:
  bool active_ = false, cuda_ = false, was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kBFloat16;
};

}  // namespace stowsim::model
