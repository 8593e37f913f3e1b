#pragma once
// Helpers of the learning tests: a plain Adam loop on fixed scenes, and the
// thresholded blade Dice.

#include <vector>

#include "model/batch.h"
#include "model/heap.h"
#include "model/loss.h"
#include "model/vulcan_voxel.h"
#include "tests/model/synthetic.h"

namespace stowsim::model::testing {

/// Thresholded blade Dice of net on `samples` (blade masked, no flip).
inline double BladeDice(VulcanVoxel& net, const std::vector<VoxelSample>& samples) {
  torch::NoGradGuard no_grad;
  const Batch b =
      MakeBatch(samples, std::vector<SampleAugment>(samples.size(), {kBladeOnly, false}));
  const torch::Tensor pred = (net->forward(b.input).select(1, 2) > 0).to(torch::kFloat32);
  const torch::Tensor truth = b.target.select(1, 2);
  const double tp = (pred * truth).sum().item<double>();
  return 2 * tp / (pred.sum().item<double>() + truth.sum().item<double>());
}

/// Adam at lr 2e-3 on the blade-only pattern with random flips; returns the losses.
inline std::vector<double> Fit(VulcanVoxel& net, const std::vector<VoxelSample>& samples, int steps,
                               double stop_dice) {
  torch::set_num_threads(2);
  KeepTensorMemoryInHeap();
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(2e-3));
  Rng rng(3);
  std::vector<double> losses;
  for (int step = 0; step < steps; ++step) {
    std::vector<SampleAugment> augment;
    for (size_t i = 0; i < samples.size(); ++i) augment.push_back({kBladeOnly, rng.Bernoulli(0.5)});
    const Batch b = MakeBatch(samples, augment);
    adam.zero_grad();
    const torch::Tensor loss = MaskedLoss(net->forward(b.input), b.target, b.mask);
    loss.backward();
    adam.step();
    losses.push_back(loss.item<double>());
    if (stop_dice > 0 && step % 25 == 24 && BladeDice(net, samples) > stop_dice) break;
  }
  return losses;
}

inline std::vector<VoxelSample> Scenes(int n) {
  std::vector<VoxelSample> out;
  for (int i = 0; i < n; ++i) out.push_back(MakeScene(200 + i).sample);
  return out;
}

}  // namespace stowsim::model::testing
