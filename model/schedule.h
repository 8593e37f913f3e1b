#pragma once
/// @file When training stops and what learning rate each epoch uses (`stowsim
/// train` and `stowsim distill`, docs/training.md "Convergence").
///
/// Everything here is a pure function of the options and of the history of
/// the epochs already trained (their validation losses), which every checkpoint
/// stores: a resumed run therefore continues its schedule and its stopping
/// rule exactly where an uninterrupted run would be.
///
/// Learning rate of epoch e (1-based) for the base rate lr:
///   constant  lr.
///   cosine    lr_min + (lr - lr_min) (1 + cos(pi (e - 1) / M)) / 2, M = the
///             run's max epochs, lr_min = lr * min_lr_fraction: lr at epoch 1,
///             falling to just above lr_min at epoch M.
///   plateau   lr, multiplied by lr_factor (not below lr_min) each time
///             lr_patience epochs in a row brought no validation loss lower than
///             every one before them (the counter restarts after each cut).
/// Early stopping (patience P > 0): the run stops after epoch e when the lowest
/// validation loss so far was reached at epoch b <= e - P, i.e. P epochs in a
/// row brought no lower one. Ties do not count as lower: the best epoch is the
/// first epoch that reached the lowest loss. Without a validation loss (NaN,
/// --val-fraction 0) nothing improves, so patience needs a validation split.

#include <optional>
#include <string>
#include <vector>

#include "model/checkpoint.h"

namespace stowsim::model {

enum class LrSchedule { kConstant, kCosine, kPlateau };

/// "constant", "cosine", "plateau".
const char* ScheduleName(LrSchedule schedule);
/// The schedule named `name` (as ScheduleName); nullopt for any other name.
std::optional<LrSchedule> ParseSchedule(const std::string& name);

struct ScheduleOptions {
  LrSchedule schedule = LrSchedule::kConstant;
  int patience = 0;               ///< early stopping; 0 = off (the run trains its max epochs)
  int lr_patience = 3;            ///< plateau: epochs without a lower validation loss per cut
  double lr_factor = 0.5;         ///< plateau: the cut
  double min_lr_fraction = 0.01;  ///< cosine and plateau: lr_min = lr * this
};

/// The learning rate of `epoch` (1-based) of a run of `max_epochs` with base
/// rate `lr`, given the `history` of the epochs before it (only its val_loss
/// is read; entries from `epoch` on are ignored).
double EpochLearningRate(const ScheduleOptions& options, double lr, int epoch, int max_epochs,
                         const std::vector<EpochStats>& history);

/// The first epoch of `history` that reached its lowest finite validation
/// loss; 0 when no epoch has one.
int BestEpoch(const std::vector<EpochStats>& history);

struct StopDecision {
  bool stop = false;   ///< no further epoch is to be trained
  int best_epoch = 0;  ///< BestEpoch of the history (0: none)
  /// Why it stops, for the run's last line, e.g. "early stop: no lower validation
  /// loss in the 5 epochs after epoch 12 (0.2310)" or "reached --max-epochs 30";
  /// empty while it goes on.
  std::string reason;
};

/// Whether a run with `history` (its epochs so far) stops before another epoch.
StopDecision DecideStop(const ScheduleOptions& options, int max_epochs,
                        const std::vector<EpochStats>& history);

}  // namespace stowsim::model
