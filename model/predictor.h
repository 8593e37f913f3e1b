#pragma once
/// @file Inference with a trained method (model/method.h): VulcanVoxel with the
/// blade channel masked (paper §3.2), or a flow-matching baseline.
///
/// Tested in tests/model/checkpoint_test.cc, method_test.cc and overfit_test.cc.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/blade.h"
#include "model/checkpoint.h"
#include "model/method.h"
#include "model/plan/sample_source.h"
#include "model/pose_extraction.h"
#include "model/vulcan_voxel.h"

namespace stowsim::model {

class Predictor {
 public:
  /// `model` is a checkpoint file or a run directory holding checkpoint.vvckpt;
  /// the method is the one the checkpoint's architecture descriptor names.
  /// Throws InputError when it is missing or not a loadable checkpoint of a
  /// method this stowsim builds, or for a bad device (see ParseDevice).
  explicit Predictor(const std::string& model, const std::string& device = "cpu",
                     ConvPath path = ConvPath::kOneDnn);  // faster at batch 1 (vulcan_voxel.h)

  const MethodInfo& method() const { return model_->info(); }
  /// The checkpoint's architecture descriptor and checksum, one line: what
  /// the teacher cache of `stowsim distill` is keyed by.
  const std::string& fingerprint() const { return fingerprint_; }
  /// The checkpoint's training state, history and TrainingData.
  const CheckpointMeta& meta() const { return meta_; }

  /// Ô_blade for the input with O_blade masked: kVoxelCount probabilities,
  /// VoxelIndex order, for the occupancy methods (vulcanvoxel; voxel-fm-voxel
  /// with its default sampling and noise seed 0). `occupy` and `object` hold
  /// kVoxelCount bytes (0/1); throws std::invalid_argument otherwise, and
  /// std::logic_error for a pose method.
  std::vector<float> PredictBlade(const std::vector<uint8_t>& occupy,
                                  const std::vector<uint8_t>& object);

  /// Top-K and candidates for one scene. `inputs` carries what the method
  /// reads (MethodInfo: voxels, rgb, points; blade and production are
  /// ignored); options.path is replaced by this predictor's path. Throws
  /// std::invalid_argument when a needed modality is missing or malformed.
  ExtractedPoses Predict(const VoxelSample& inputs, const BladeSpec& spec,
                         InferenceOptions options);

  /// Ô_blade of one scene for the occupancy methods (kVoxelCount
  /// probabilities, VoxelIndex order), empty for the pose methods; inputs as
  /// for Predict. For VulcanVoxel and VV Distill, Predict's poses are
  /// ExtractPoses of exactly this.
  std::vector<float> BladeProbability(const VoxelSample& inputs, InferenceOptions options);

 private:
  Batch SceneBatch(const VoxelSample& inputs) const;

  std::unique_ptr<MethodModel> model_;
  torch::Device device_;
  ConvPath path_;
  std::string fingerprint_;
  CheckpointMeta meta_;
};

}  // namespace stowsim::model
