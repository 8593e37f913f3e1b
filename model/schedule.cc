#include "model/schedule.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace stowsim::model {

const char* ScheduleName(LrSchedule schedule) {
  switch (schedule) {
    case LrSchedule::kConstant:
      return "constant";
    case LrSchedule::kCosine:
      return "cosine";
    case LrSchedule::kPlateau:
      return "plateau";
  }
  return "?";
}

std::optional<LrSchedule> ParseSchedule(const std::string& name) {
  for (LrSchedule s : {LrSchedule::kConstant, LrSchedule::kCosine, LrSchedule::kPlateau}) {
    if (name == ScheduleName(s)) return s;
  }
  return std::nullopt;
}

double EpochLearningRate(const ScheduleOptions& options, double lr, int epoch, int max_epochs,
                         const std::vector<EpochStats>& history) {
  const double lr_min = lr * options.min_lr_fraction;
  switch (options.schedule) {
    case LrSchedule::kConstant:
      return lr;
    case LrSchedule::kCosine: {
      const double t = static_cast<double>(epoch - 1) / std::max(max_epochs, 1);
      return lr_min + (lr - lr_min) * 0.5 * (1 + std::cos(M_PI * std::clamp(t, 0.0, 1.0)));
    }
    case LrSchedule::kPlateau: {
      double rate = lr, best = std::numeric_limits<double>::infinity();
      int stale = 0;
      for (const EpochStats& e : history) {
        if (e.epoch >= epoch) break;
        if (e.val_loss < best) {  // NaN never improves
          best = e.val_loss;
          stale = 0;
        } else if (++stale >= options.lr_patience) {
          rate = std::max(rate * options.lr_factor, lr_min);
          stale = 0;
        }
      }
      return rate;
    }
  }
  return lr;
}

int BestEpoch(const std::vector<EpochStats>& history) {
  int best = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (const EpochStats& e : history) {
    if (e.val_loss < lowest) {
      lowest = e.val_loss;
      best = e.epoch;
    }
  }
  return best;
}

StopDecision DecideStop(const ScheduleOptions& options, int max_epochs,
                        const std::vector<EpochStats>& history) {
  StopDecision d;
  d.best_epoch = BestEpoch(history);
  double lowest = 0;
  for (const EpochStats& e : history) {
    if (e.epoch == d.best_epoch) lowest = e.val_loss;
  }
  const int done = history.empty() ? 0 : history.back().epoch;
  if (options.patience > 0 && done - d.best_epoch >= options.patience) {
    d.stop = true;
    char why[160];
    if (d.best_epoch == 0) {
      std::snprintf(why, sizeof why, "early stop: no validation loss in %d epochs", done);
    } else {
      std::snprintf(why, sizeof why,
                    "early stop: no lower validation loss in the %d epochs after epoch %d (%.4f)",
                    done - d.best_epoch, d.best_epoch, lowest);
    }
    d.reason = why;
  } else if (done >= max_epochs) {
    d.stop = true;
    d.reason = "reached --max-epochs " + std::to_string(max_epochs);
  }
  return d;
}

}  // namespace stowsim::model
