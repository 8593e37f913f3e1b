#pragma once
// What `stowsim train` and `stowsim distill` share: the training options, the
// checks before any work, and the run with its progress bar and log.

#include <cstddef>

#include <CLI/CLI.hpp>

#include "io/dataset.h"
#include "model/method.h"
#include "model/plan/sample_source.h"
#include "model/trainer.h"

namespace stowsim::apps {

struct TrainingFlags {
  bool quiet = false;                 ///< no progress bar
  bool fresh = false;                 ///< --no-resume
  bool allow_mixed_versions = false;  ///< --allow-mixed-versions
};

/// --epochs, --batch, --lr, --threads, --device, --seed, --val-fraction,
/// --no-resume, --quiet and --allow-mixed-versions on `cmd`.
void AddTrainingOptions(CLI::App* cmd, model::TrainOptions* opt, TrainingFlags* flags);

/// Throws InputError for options model::CheckTrainOptions refuses, --no-resume
/// with an existing checkpoint in opt.out_dir, or a bad --device.
void CheckTrainingStart(const model::TrainOptions& opt, const TrainingFlags& flags);

/// Refuses training data of several data versions (io::CheckDataVersions
/// over every shard of `index`, the validation episodes' too) with InputError
/// unless flags.allow_mixed_versions, which prints a note on stdout instead.
/// Returns what the checkpoints record of the data (model::TrainingData): its
/// data versions, this stowsim's voxel grid, channels and perception settings.
model::TrainingData CheckTrainingData(const io::DatasetIndex& index, const TrainingFlags& flags);

/// Trains `info` on `source` (from `datasets` directories) with `opt`,
/// printing the split, a progress bar and per-epoch lines; writes
/// <out>/log.png at the end. Returns the exit code (0).
int RunTraining(const model::SampleSource& source, const model::MethodInfo& info,
                const model::TrainOptions& opt, size_t datasets, const TrainingFlags& flags);

}  // namespace stowsim::apps
