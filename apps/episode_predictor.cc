#include "apps/episode_predictor.h"

#include <chrono>

#include "apps/method_inputs.h"
#include "core/rng.h"
#include "core/share_dir.h"
#include "model/pose_extraction.h"

namespace stowsim::apps {

EpisodePredictor::EpisodePredictor(const std::string& model, const std::string& device,
                                   const PredictionSettings& settings)
    : predictor_(model, device), spec_(LoadBladeSpec(BladeUrdfPath())), settings_(settings) {}

model::InferenceOptions EpisodePredictor::Inference() const {
  model::InferenceOptions inference;
  inference.k = settings_.k;
  inference.candidates = settings_.candidates;
  inference.samples = settings_.samples;
  inference.steps = settings_.steps;
  return inference;
}

io::PredictionFile EpisodePredictor::FileFor(const std::string& source) const {
  io::PredictionFile file;
  file.method = settings_.name.empty() ? std::string(info().name) : settings_.name;
  file.inputs = info().inputs;
  if (info().samples > 0) {
    const model::InferenceOptions inference = Inference();
    file.inputs += ", " + std::to_string(model::SamplesOf(info(), inference)) + " samples × " +
                   std::to_string(model::StepsOf(info(), inference)) + " Euler steps";
  }
  file.k = settings_.k;
  file.candidates = settings_.candidates;
  file.dataset = source;
  if (info().teacher) file.teacher = model::Info(model::MethodId::kVulcanVoxel).name;
  return file;
}

io::EpisodePrediction EpisodePredictor::Predict(const io::EpisodeInputs& in, double* seconds,
                                                std::vector<float>* probability) {
  const model::VoxelSample sample = SampleFor(in, info());
  model::InferenceOptions inference = Inference();
  inference.seed = Rng::DeriveSeed(settings_.seed, in.index);
  model::ExtractionOptions extraction;
  extraction.k = settings_.k;
  extraction.candidates = settings_.candidates;
  const auto start = std::chrono::steady_clock::now();
  // VulcanVoxel's and the student's poses are the extraction of their Ô_blade,
  // which the file keeps thresholded (the report's distillation table).
  std::vector<float> blade;
  model::ExtractedPoses poses;
  if (info().id == model::MethodId::kVulcanVoxel || info().id == model::MethodId::kVvDistill) {
    blade = predictor_.BladeProbability(sample, inference);
    poses = model::ExtractPoses(blade, spec_, extraction);
  } else {
    poses = predictor_.Predict(sample, spec_, inference);
  }
  *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::EpisodePrediction e;
  for (float p : blade) e.blade_occupancy.push_back(p >= 0.5f ? 1 : 0);
  e.episode = in.index;
  e.content_hash = in.content_hash;
  for (const auto& p : poses.top_k) e.top_k.push_back({p.placement, p.score});
  for (const auto& p : poses.candidates) e.candidates.push_back({p.placement, p.score});
  if (probability) *probability = std::move(blade);
  return e;
}

}  // namespace stowsim::apps
