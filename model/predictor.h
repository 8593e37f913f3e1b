#pragma once
/// @file Inference: a trained VulcanVoxel, the blade channel masked (paper §3.2).

#include <cstdint>
#include <string>
#include <vector>

#include "model/vulcan_voxel.h"

namespace stowsim::model {

class Predictor {
 public:
  /// `model` is a checkpoint file or a run directory holding checkpoint.vvckpt.
  /// Throws InputError when it is missing or not a loadable checkpoint of this
  /// architecture, or for a bad device (see ParseDevice).
  explicit Predictor(const std::string& model, const std::string& device = "cpu",
                     ConvPath path = ConvPath::kOneDnn);  // faster at batch 1 (vulcan_voxel.h)

  /// Ô_blade = sigmoid(logits of the blade channel) for the input with O_blade
  /// masked: kVoxelCount probabilities, VoxelIndex order. `occupy` and
  /// `object` hold kVoxelCount bytes (0/1); throws std::invalid_argument otherwise.
  std::vector<float> PredictBlade(const std::vector<uint8_t>& occupy,
                                  const std::vector<uint8_t>& object);

  VulcanVoxel& net() { return net_; }

 private:
  VulcanVoxel net_;
  torch::Device device_;
  ConvPath path_;
};

}  // namespace stowsim::model
