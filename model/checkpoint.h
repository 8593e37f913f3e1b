#pragma once
/// @file VulcanVoxel checkpoints: one file holding the architecture descriptor,
/// a format version, the training state and the network (and optimizer) weights.
///
/// Layout (docs/model.md): four text header lines
///   stowsim-vulcanvoxel-checkpoint
///   format_version=1
///   architecture=<VulcanVoxelImpl::Descriptor()>
///   sizes=<meta bytes> <model bytes> <optimizer bytes>
/// then the three blobs (meta: key=value text lines; model and optimizer:
/// torch::serialize archives) and a trailer line "fnv1a64=<16 hex digits>"
/// over the blobs. Written atomically (core/atomic_file.h).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "model/vulcan_voxel.h"

namespace stowsim::model {

constexpr int kCheckpointFormatVersion = 1;

/// One line of the training log.
struct EpochStats {
  int epoch = 0;  ///< 1-based
  double train_loss = 0, val_loss = 0, val_blade_dice = 0, val_blade_iou = 0;
  double samples_per_s = 0;
};

/// Training state stored with the weights.
struct CheckpointMeta {
  int epochs_done = 0;
  uint64_t seed = 0;
  int batch = 32;
  double lr = 1e-4;
  double val_fraction = 0.1;
  std::vector<EpochStats> history;
};

/// Writes `path` atomically. `optimizer` may be null (no optimizer blob).
void SaveCheckpoint(const std::string& path, VulcanVoxel& net, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta);

/// Loads the weights into `net` (and the optimizer state into `optimizer` if
/// not null and stored). Throws InputError "<path>: <field> = <value>, <rule>"
/// for a missing, truncated or damaged file, another format version or another
/// architecture.
CheckpointMeta LoadCheckpoint(const std::string& path, VulcanVoxel& net,
                              torch::optim::Adam* optimizer = nullptr);

}  // namespace stowsim::model
