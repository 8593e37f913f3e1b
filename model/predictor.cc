#include "model/predictor.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/heap.h"
#include "model/trainer.h"

namespace stowsim::model {

Predictor::Predictor(const std::string& model, const std::string& device, ConvPath path)
    : device_(ParseDevice(device)), path_(path) {
  KeepTensorMemoryInHeap();
  std::string file = model;
  if (std::filesystem::is_directory(model)) file = CheckpointPath(model);
  if (!std::filesystem::exists(file)) {
    ThrowInputError(model, "checkpoint", "(missing)",
                    "must be a checkpoint file or a run directory holding checkpoint.vvckpt");
  }
  model_ = MakeMethodModel(CheckpointMethod(file).id, 0);
  const std::string architecture = model_->Descriptor();
  meta_ = LoadCheckpoint(file, model_->weights(), architecture);
  // A model of another grid or channel layout would read these voxels wrong.
  const std::pair<const char*, std::pair<std::string, std::string>> layout[] = {
      {"voxel_grid", {meta_.data.voxel_grid, VoxelGridDescriptor()}},
      {"voxel_channels", {meta_.data.voxel_channels, VoxelChannelsDescriptor()}}};
  for (const auto& [field, recorded_ours] : layout) {
    const auto& [recorded, ours] = recorded_ours;
    if (!recorded.empty() && recorded != ours) {
      ThrowInputError(
          file, field, "\"" + recorded + "\"",
          "the model was trained on voxels of another layout; this stowsim's is \"" + ours + "\"");
    }
  }
  {
    // The sealed file ends with its checksum line (model/checkpoint.h).
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    const std::streamoff size = in.tellg();
    const std::streamoff tail = std::min<std::streamoff>(size, 64);
    std::string last(static_cast<size_t>(tail), '\0');
    in.seekg(size - tail);
    in.read(last.data(), tail);
    const size_t at = last.rfind("xxh3-64=");
    fingerprint_ = architecture + " " +
                   (at == std::string::npos ? std::string("(no checksum)")
                                            : last.substr(at, last.find('\n', at) - at));
  }
  model_->weights().to(device_);
  model_->weights().eval();
}

Batch Predictor::SceneBatch(const VoxelSample& inputs) const {
  const MethodInfo& info = model_->info();
  VoxelSample s;
  s.episode = inputs.episode;
  if (info.voxels) {
    s.occupy = inputs.occupy;
    s.object = inputs.object;
    s.blade.assign(kVoxelCount, 0);
  }
  if (info.rgb) {
    if (inputs.rgb.empty()) throw std::invalid_argument("Predict: the method needs the RGB crop");
    s.rgb = inputs.rgb;
  }
  if (info.points) {
    if (inputs.points.empty()) throw std::invalid_argument("Predict: the method needs the points");
    s.points = inputs.points;
  }
  if (info.camera) {
    if (!inputs.has_camera) throw std::invalid_argument("Predict: the method needs the camera");
    s.camera_B = inputs.camera_B;
    s.has_camera = true;
  }
  return ToDevice(MakeBatch({s}, {SampleAugment{kBladeOnly, false}}), device_);
}

std::vector<float> Predictor::PredictBlade(const std::vector<uint8_t>& occupy,
                                           const std::vector<uint8_t>& object) {
  if (!model_->info().voxels) {
    throw std::logic_error(std::string("PredictBlade: ") + model_->info().name +
                           " predicts no occupancy");
  }
  VoxelSample s;
  s.occupy = occupy;
  s.object = object;
  InferenceOptions o;
  o.path = path_;
  std::vector<float> p = model_->BladeProbability(SceneBatch(s), o);
  if (p.empty()) {
    throw std::logic_error(std::string("PredictBlade: ") + model_->info().name +
                           " predicts no occupancy");
  }
  return p;
}

std::vector<float> Predictor::BladeProbability(const VoxelSample& inputs,
                                               InferenceOptions options) {
  options.path = path_;
  return model_->BladeProbability(SceneBatch(inputs), options);
}

ExtractedPoses Predictor::Predict(const VoxelSample& inputs, const BladeSpec& spec,
                                  InferenceOptions options) {
  options.path = path_;
  return model_->Predict(SceneBatch(inputs), spec, options);
}

}  // namespace stowsim::model
