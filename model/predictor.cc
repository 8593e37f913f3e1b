#include "model/predictor.h"

#include <filesystem>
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
  LoadCheckpoint(file, net_);
  net_->to(device_);
  net_->eval();
}

std::vector<float> Predictor::PredictBlade(const std::vector<uint8_t>& occupy,
                                           const std::vector<uint8_t>& object) {
  VoxelSample s;
  s.occupy = occupy;
  s.object = object;
  s.blade.assign(kVoxelCount, 0);
  const Batch b = MakeBatch({s}, {SampleAugment{kBladeOnly, false}});
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = net_->forward(b.input.to(device_), path_);
  const torch::Tensor p = torch::sigmoid(logits.select(1, 2)).contiguous().to(torch::kCPU);
  const float* data = p.data_ptr<float>();
  return std::vector<float>(data, data + kVoxelCount);
}

}  // namespace stowsim::model
