#include "model/precision.h"

#include <ATen/autocast_mode.h>

namespace stowsim::model {

const char* PrecisionName(Precision precision) {
  return precision == Precision::kBFloat16 ? "bf16" : "fp32";
}

std::optional<Precision> ParsePrecision(const std::string& name) {
  for (Precision p : {Precision::kFloat32, Precision::kBFloat16}) {
    if (name == PrecisionName(p)) return p;
  }
  return std::nullopt;
}

ConvPath TrainingPath(Precision precision, ConvPath fp32_path) {
  return precision == Precision::kBFloat16 ? ConvPath::kOneDnn : fp32_path;
}

torch::Tensor TrainingLoss(MethodModel& method, const Batch& batch, Rng* noise, Precision precision,
                           ConvPath fp32_path, const torch::Device& device) {
  const AutocastScope autocast(precision, device);
  return method.Loss(batch, noise, TrainingPath(precision, fp32_path));
}

AutocastScope::AutocastScope(Precision precision, const torch::Device& device)
    : active_(precision == Precision::kBFloat16), cuda_(device.is_cuda()) {
  if (!active_) return;
  if (cuda_) {
    was_enabled_ = at::autocast::is_enabled();
    was_dtype_ = at::autocast::get_autocast_gpu_dtype();
    at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
    at::autocast::set_enabled(true);
  } else {
    was_enabled_ = at::autocast::is_cpu_enabled();
    was_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::set_cpu_enabled(true);
  }
  at::autocast::increment_nesting();
}

AutocastScope::~AutocastScope() {
  if (!active_) return;
  // The cache of casted weights lives until the outermost scope ends.
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  if (cuda_) {
    at::autocast::set_enabled(was_enabled_);
    at::autocast::set_autocast_gpu_dtype(was_dtype_);
  } else {
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
  }
}

}  // namespace stowsim::model
