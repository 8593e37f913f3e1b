#pragma once
/// @file Checkpoints of every method (model/method.h): one file holding the architecture
/// descriptor, a format version, the training state and the network (and optimizer) weights.
///
/// Layout (format 2, docs/model.md): one torch archive
/// (torch::serialize::OutputArchive, a TorchScript zip file that
/// InputArchive::load_from opens as it is) followed by a 25-byte trailer line
/// "xxh3-64=<16 hex digits>\n", the XXH3-64 of every archive byte. The archive
/// holds the IValues
///   format          "stowsim-vulcanvoxel-checkpoint"
///   format_version  2
///   architecture    VulcanVoxelImpl::Descriptor()
///   epochs_done, seed (uint64 stored as its int64 bit pattern), batch, lr,
///   val_fraction
///   history_epoch, history_train_loss, history_val_loss,
///   history_val_blade_dice, history_val_blade_iou, history_samples_per_s,
///   history_lr      (one list entry per epoch)
///   schedule, patience, lr_patience, lr_factor, min_lr_fraction, max_epochs
///                   (model/schedule.h)
///   precision       "fp32" or "bf16" (model/precision.h)
///   data_versions, voxel_grid, voxel_channels, perception, weights_only
///                   (TrainingData and CheckpointMeta::weights_only)
/// (history_lr, the schedule fields, precision and the last five are optional: a
/// checkpoint written before them reads as the defaults of CheckpointMeta)
/// and the nested archives "model" (the weights) and, when saved with one,
/// "optimizer" (the Adam state). Written atomically (core/atomic_file.h).
///
/// Format 1 (a text header "stowsim-vulcanvoxel-checkpoint", key=value meta and
/// an FNV-1a trailer) is refused with a message saying so; see LoadCheckpoint.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "model/method.h"
#include "model/vulcan_voxel.h"

namespace stowsim::model {

constexpr int kCheckpointFormatVersion = 2;

/// One line of the training log.
struct EpochStats {
  int epoch = 0;  ///< 1-based
  double train_loss = 0, val_loss = 0, val_blade_dice = 0, val_blade_iou = 0;
  double samples_per_s = 0;
  double lr = 0;  ///< the epoch's learning rate (model/schedule.h)
};

/// What a model was trained on, recorded with its weights so that `predict`
/// can hold it against the data it is given (docs/model.md, Exported models).
/// Empty fields: not recorded (a checkpoint from before they existed).
struct TrainingData {
  /// The training shards' data versions (io/dataset.h), ascending,
  /// each once: more than one only with --allow-mixed-versions.
  std::vector<int64_t> data_versions;
  std::string voxel_grid;      ///< VoxelGridDescriptor() of the stowsim that trained it
  std::string voxel_channels;  ///< VoxelChannelsDescriptor() of that stowsim
  /// The perception settings of that stowsim (perception::DescribeOptions),
  /// which made the voxels of its data version.
  std::string perception;
};

/// The history as the training log, `<out>/log.csv`: a header line "epoch,
/// train_loss,val_loss,val_blade_dice,val_blade_iou,lr,samples_per_s", then one
/// line per epoch (6 significant digits).
std::string HistoryCsv(const std::vector<EpochStats>& history);

/// Training state stored with the weights.
struct CheckpointMeta {
  int epochs_done = 0;
  uint64_t seed = 0;
  int batch = 32;
  double lr = 1e-4;
  double val_fraction = 0.1;
  std::vector<EpochStats> history;
  /// The learning-rate schedule and stopping rule (model/schedule.h) and the
  /// max epochs the cosine schedule spans; a checkpoint from before them reads
  /// as constant, no early stopping, max_epochs 0 (not recorded).
  std::string schedule = "constant";
  int patience = 0, lr_patience = 3;
  double lr_factor = 0.5, min_lr_fraction = 0.01;
  int max_epochs = 0;
  /// The training steps' precision (model/precision.h); "fp32" for a
  /// checkpoint from before it was recorded.
  std::string precision = "fp32";
  TrainingData data;
  /// Written by ExportWeightsOnly: no optimizer state, so training cannot
  /// continue from it.
  bool weights_only = false;
};

/// Writes `path` atomically: `net`'s parameters under the descriptor
/// `architecture` (MethodModel::Descriptor, model/method.h). `optimizer` may be
/// null (no optimizer state).
void SaveCheckpoint(const std::string& path, torch::nn::Module& net,
                    const std::string& architecture, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta);
/// The same for VulcanVoxel (its descriptor).
void SaveCheckpoint(const std::string& path, VulcanVoxel& net, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta);

/// The architecture descriptor of a checkpoint, after the same file checks as
/// LoadCheckpoint (which method a run directory holds).
std::string ReadCheckpointArchitecture(const std::string& path);

/// Loads the weights into `net` (and the optimizer state into `optimizer` if
/// not null and stored). Throws InputError "<path>: <field> = <value>, <rule>"
/// for a missing, truncated or damaged file, a format-1 checkpoint (the rule
/// says to retrain or to read it with a stowsim from before format 2), another
/// format version or another architecture.
/// `architecture` is the descriptor `net` was built as; a checkpoint of any
/// other is refused.
CheckpointMeta LoadCheckpoint(const std::string& path, torch::nn::Module& net,
                              const std::string& architecture,
                              torch::optim::Adam* optimizer = nullptr);
/// The same for VulcanVoxel.
CheckpointMeta LoadCheckpoint(const std::string& path, VulcanVoxel& net,
                              torch::optim::Adam* optimizer = nullptr);

/// The method whose architecture descriptor the checkpoint at `path` stores.
/// Throws InputError as ReadCheckpointArchitecture, and for a descriptor that
/// no method of this stowsim builds.
const MethodInfo& CheckpointMethod(const std::string& path);

/// The meta of a checkpoint (after the same file checks as LoadCheckpoint)
/// without building its network.
CheckpointMeta ReadCheckpointMeta(const std::string& path);

/// Writes `to` atomically: the checkpoint `from` (of any method of
/// model/method.h) without its optimizer state, with weights_only set and
/// everything else (architecture, training state, history, TrainingData)
/// kept; the weights are bit-for-bit those of `from`. Returns the meta
/// written. Throws InputError as LoadCheckpoint for a bad `from`, and for a
/// `from` whose architecture no method of this stowsim builds.
CheckpointMeta ExportWeightsOnly(const std::string& from, const std::string& to);

}  // namespace stowsim::model
