#pragma once
/// @file What the trainer feeds a network, without libtorch: the train /
/// validation split, the epoch's seeded sample order and augmentations, and
/// one sample's masked voxel input (paper §3.2 "Training", DESIGN.md §5).
///
/// Built as its own library (stowsim::model_plan, core only) so that the
/// Python package (python/, stowsim.torch.VoxelDataset) gives exactly the
/// trainer's samples from the same code without linking libtorch.
///
/// A mask pattern is a bit set over the three occupancy channels: bit 0
/// O_occupy, bit 1 O_object, bit 2 O_blade; training draws one of the 7
/// non-empty patterns uniformly per sample, inference uses kBladeOnly.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "model/plan/sample_source.h"

namespace stowsim::model {

constexpr int kBladeOnly = 4;

/// One sample's augmentation: which channels are masked, and whether it is
/// mirrored in y (iy <-> 31 - iy, the horizontal flip).
struct SampleAugment {
  int pattern = kBladeOnly;  ///< 1..7
  bool flip = false;
};

/// A uniform pattern in 1..7 and a fair coin for the flip, from `rng`.
SampleAugment DrawAugment(Rng* rng);

/// One sample of an epoch: an index into the SampleSource and its augmentation.
struct PlannedSample {
  size_t index;
  SampleAugment augment;
};

/// Whether an episode belongs to the validation split: a fixed hash
/// (SplitMix64) of the episode index, mapped to [0, 1), is below `fraction`.
/// Independent of the seed, so every run on a dataset shares its split.
bool IsValidationEpisode(uint64_t episode, double fraction);

/// The source's samples split by IsValidationEpisode: indices into `source`.
struct EpisodeSplit {
  std::vector<size_t> train, validation;
};
EpisodeSplit SplitEpisodes(const SampleSource& source, double val_fraction);

/// The epoch's sample order over `train` (indices into `source`): blocks
/// (SampleSource::block, one shard) shuffled, the samples of each block
/// shuffled and kept together; one augmentation per sample (with
/// `all_patterns` false every pattern is kBladeOnly, the flip still drawn).
/// All from Rng(DeriveSeed(seed, 1000 + epoch)).
std::vector<PlannedSample> PlanEpoch(const SampleSource& source, const std::vector<size_t>& train,
                                     uint64_t seed, int epoch, bool all_patterns);

/// One sample's network input, target and mask, written to caller buffers:
/// input 6 x 32³ values (channel c < 3: the sample's channel c, or 0 where c
/// is masked; channel 3 + c: 1 where c is masked, else 0), target 3 x 32³ (the
/// unmasked truth) and mask 3 (1 = masked); all mirrored in y with the flip.
/// VoxelIndex order ([x][y][z]) within each channel. T is float (the
/// trainer's tensors) or uint8_t (the same 0 / 1 values in a quarter of the
/// bytes, for stowsim.torch). Throws std::invalid_argument if a channel does
/// not hold kVoxelCount bytes.
template <typename T>
void FillVoxelSample(const VoxelSample& sample, const SampleAugment& augment, T* input, T* target,
                     T* mask);

}  // namespace stowsim::model
