#pragma once
/// @file Batch assembly (paper §3.2 "Training", DESIGN.md §5): the masked
/// voxel input of model/plan/epoch_plan.h, and the other modalities, as tensors.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "model/plan/epoch_plan.h"
#include "model/plan/sample_source.h"

namespace stowsim::model {

/// Network input, targets and mask for a list of samples (CPU tensors):
/// input [N, 6, 32, 32, 32] (a masked channel is 0 and its M channel 1, an
/// unmasked channel copies the sample and its M channel is 0), target
/// [N, 3, 32, 32, 32] (the unmasked truth, flipped like the input) and mask
/// [N, 3] (1 = masked). Throws std::invalid_argument if a channel does not
/// hold kVoxelCount bytes, or if some samples carry a modality and others not.
/// Beyond the voxels, where the samples carry them (else undefined tensors):
/// rgb [N, 3, S, S] in [-0.5, 0.5] (flipped horizontally with the sample),
/// points [N, P, 3] normalised by NormalisePoint (model/pose_codec.h, y negated
/// with the flip), pose [N, kPoseDims] the encoded production pose (mirrored
/// with the flip). With no voxel channels in any sample, input, target and
/// mask are undefined too. For the student (model/student.h): teacher
/// [N, 1, 32, 32, 32] the teacher's Ô_blade in [0, 1] (flipped with the
/// sample), and, from each sample's camera centre, lift [N, kLiftCells] (int64)
/// and lift_features [N, kLiftFeatures, 16, 16, 16] (model/lifting.h; a
/// flipped sample's camera is mirrored in y, which mirrors the lifting exactly
/// as the flip mirrors the crop).
/// In data-parallel training (model/distributed.h) a rank's batch is rows
/// [first_row, first_row + N) of a global batch of global_rows samples; the
/// flow methods draw the whole global batch's noise and take their rows, so
/// the ranks together draw what one process would. global_rows 0: the batch is whole.
struct Batch {
  torch::Tensor input, target, mask;
  torch::Tensor rgb, points, pose;
  torch::Tensor teacher, lift, lift_features;
  int64_t first_row = 0, global_rows = 0;
};

/// The batch's sample count (0 for an empty Batch).
int64_t BatchRows(const Batch& batch);
Batch MakeBatch(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment);

/// The batch's defined tensors moved to `device`.
Batch ToDevice(const Batch& batch, const torch::Device& device);

/// Mirrors a [..., 32, 32, 32] tensor in y (dimension -2).
torch::Tensor FlipY(const torch::Tensor& t);

}  // namespace stowsim::model
