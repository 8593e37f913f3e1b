#pragma once
/// @file Training any method of model/method.h: VulcanVoxel (paper §3.2,
/// DESIGN.md §5) and the four flow-matching baselines (docs/baselines.md).
///
/// Adam (lr 1e-4), batches of 32, a random y mirror per sample. VulcanVoxel:
/// one of the 7 mask patterns per sample drawn uniformly, loss MaskedLoss
/// (model/loss.h). The baselines: the blade channel masked, the
/// flow-matching loss of the method, noise and times from Rng(seed, epoch).
/// Samples stream from a SampleSource through a background loader thread.
/// Reproducible: every draw comes from core Rng seeded by (seed, epoch), the
/// weights start from Rng(seed), so a run is repeated bit for bit given the
/// seed, the data and the thread count (and resumes after any complete epoch
/// exactly as it would have continued).
///
/// The learning rate follows options.schedule and the run stops early by its
/// patience (model/schedule.h); `epochs` is the most it trains.
///
/// Files in out_dir: checkpoint.vvckpt (after every epoch, atomic; model/checkpoint.h),
/// best.vvckpt (the weights of the epoch with the lowest validation loss so far,
/// weights only, written before that epoch's checkpoint.vvckpt) and log.csv
/// (epoch,train_loss,val_loss,val_blade_dice,val_blade_iou,lr,samples_per_s).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/option_checks.h"
#include "model/checkpoint.h"
#include "model/distributed.h"
#include "model/method.h"
#include "model/plan/epoch_plan.h"
#include "model/plan/sample_source.h"
#include "model/precision.h"
#include "model/schedule.h"
#include "model/vulcan_voxel.h"

namespace stowsim::model {

struct TrainOptions {
  std::string out_dir;  ///< created if missing
  int epochs = 10;      ///< the most epochs (a resumed run continues up to this)
  int batch = 32;
  double lr = 1e-4;
  int threads = 0;             ///< torch::set_num_threads; 0 = leave libtorch's default
  std::string device = "cpu";  ///< "cpu" or "cuda"
  uint64_t seed = 0;
  double val_fraction = 0.1;  ///< of episodes, chosen by IsValidationEpisode
  bool resume = true;         ///< continue from out_dir/checkpoint.vvckpt when it exists
  /// The float32 steps' and validation's path (faster at batch 32, vulcan_voxel.h);
  /// bf16 steps take TrainingPath's.
  ConvPath path = ConvPath::kReference;
  MethodId method = MethodId::kVulcanVoxel;
  /// The training steps' arithmetic (model/precision.h); validation runs in
  /// float32. A resumed run must keep it.
  Precision precision = Precision::kFloat32;
  /// The learning-rate schedule and early stopping. A resumed run must keep
  /// the schedule, lr_patience, lr_factor, min_lr_fraction and, for cosine,
  /// epochs (they decide its learning rates); patience, and otherwise epochs,
  /// may change.
  ScheduleOptions schedule;
  /// Recorded in every checkpoint (model/checkpoint.h). A resumed run whose
  /// checkpoint records other data versions is refused unless
  /// allow_mixed_versions, which records both.
  TrainingData data;
  bool allow_mixed_versions = false;
  /// Data-parallel training over processes (model/distributed.h): each rank
  /// trains on its slice of every global batch of `batch`; rank 0 alone
  /// validates and writes out_dir (which every rank reads on resume, so it
  /// must be shared). Unset fields (world_size 0, rank -1) come from the
  /// environment (ResolveDistributed).
  DistributedOptions distributed;
};

struct TrainProgress {
  int epoch = 0, epochs = 0;   ///< epoch is 1-based
  size_t done = 0, total = 0;  ///< training samples of this epoch
  double loss = 0;             ///< running mean of this epoch's batch losses
  double samples_per_s = 0;
  double eta_s = 0;  ///< for the whole run
  size_t steps = 0;  ///< optimiser steps of this epoch so far
  /// Data-parallel runs: seconds of this epoch spent in the gradient
  /// all-reduce (waiting for the slowest rank included).
  double allreduce_s = 0;
};

struct TrainCallbacks {
  std::function<void(const TrainProgress&)> progress;  ///< after every batch
  std::function<void(const EpochStats&)> epoch_end;    ///< after the checkpoint is written
  /// Data-parallel runs, every rank, after each epoch: the digest (XXH64 of
  /// the weights' bytes) that all ranks were checked to share.
  std::function<void(int epoch, uint64_t digest)> ranks_agree;
};

/// XXH64 of the bytes of every parameter and buffer of `net`, in order.
uint64_t WeightsDigest(torch::nn::Module& net);

// IsValidationEpisode, EpisodeSplit and SplitEpisodes: model/plan/epoch_plan.h.

/// The options that cannot run, named by flag ("--epochs = 0, must be >= 1"):
/// an empty out_dir, epochs or batch < 1, lr not finite and > 0, threads < 0,
/// val_fraction outside [0, 1), patience < 0 or > 0 without a validation
/// split, lr_patience < 1, lr_factor outside (0, 1), min_lr_fraction outside
/// [0, 1]; none for valid options. Train throws
/// InputError "command line: <the first>" before any work.
OptionChecks CheckTrainOptions(const TrainOptions& options);

/// Throws InputError("command line", "--batch", …) unless batch >= world_size
/// (every rank needs a row of every full batch).
void CheckGlobalBatch(int batch, int world_size);

/// out_dir + "/checkpoint.vvckpt".
std::string CheckpointPath(const std::string& out_dir);
/// out_dir + "/best.vvckpt".
std::string BestCheckpointPath(const std::string& out_dir);

/// "cpu" or "cuda" as a torch device; throws InputError("command line",
/// "--device", …) for anything else or for cuda without a usable CUDA.
torch::Device ParseDevice(const std::string& device);

/// Trains and returns the whole history (including resumed epochs; in a
/// data-parallel run rank 0's validation loss is shared with every rank, for
/// the schedule, and the blade Dice and IoU are NaN on ranks other than 0).
/// A run whose history already meets its stopping rule trains nothing. Throws
/// InputError for bad options (named as command-line flags), an empty split,
/// or a checkpoint in out_dir made with another method, seed, batch, lr, val_fraction,
/// precision or schedule (above),
/// on other data versions (without allow_mixed_versions), or exported weights-only.
std::vector<EpochStats> Train(const SampleSource& source, const TrainOptions& options,
                              const TrainCallbacks& callbacks = {});

}  // namespace stowsim::model
