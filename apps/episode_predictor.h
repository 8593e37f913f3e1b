#pragma once
// One trained model applied episode by episode, as `stowsim predict` does and
// as the Python `stowsim.models` extension does (docs/python.md, Models): the
// same inputs (apps/method_inputs.h), inference, pose extraction and the
// thresholded Ô_blade, so a prediction from Python equals the CLI's file.

#include <string>
#include <vector>

#include "core/blade.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "model/method.h"
#include "model/predictor.h"

namespace stowsim::apps {

/// What one prediction asks for: `stowsim predict`'s --k, --candidates,
/// --samples, --steps, --seed and --name.
struct PredictionSettings {
  int k = 5, candidates = 100, samples = 0, steps = 0;
  uint64_t seed = 0;
  std::string name;  ///< the file's method name (its row in a report); "" = the method's
};

class EpisodePredictor {
 public:
  /// `model` as model::Predictor's (a checkpoint or a run directory).
  EpisodePredictor(const std::string& model, const std::string& device,
                   const PredictionSettings& settings);

  const model::Predictor& predictor() const { return predictor_; }
  const model::MethodInfo& info() const { return predictor_.method(); }
  const BladeSpec& spec() const { return spec_; }
  const PredictionSettings& settings() const { return settings_; }
  void set_settings(const PredictionSettings& settings) { settings_ = settings; }

  /// The prediction file's header fields for `source` (a dataset or a view
  /// folder), its method settings().name unless that is empty.
  io::PredictionFile FileFor(const std::string& source) const;

  /// One episode: placements and, for the occupancy methods (VulcanVoxel, VV
  /// Distill), Ô_blade thresholded at 0.5; the probabilities into
  /// *probability when given (empty for the pose methods). Adds the inference
  /// time (no reading, no preprocessing) to *seconds. The flow samples' noise
  /// derives from settings().seed and the episode index.
  io::EpisodePrediction Predict(const io::EpisodeInputs& in, double* seconds,
                                std::vector<float>* probability = nullptr);

 private:
  model::InferenceOptions Inference() const;

  model::Predictor predictor_;
  BladeSpec spec_;
  PredictionSettings settings_;
};

}  // namespace stowsim::apps
