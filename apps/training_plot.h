#pragma once
// The training curves of `stowsim train` as a PNG (OpenCV): train and
// validation loss on the left axis, validation blade Dice and IoU on the right,
// and a vertical line at the best epoch (the lowest validation loss).

#include <string>
#include <vector>

#include "model/checkpoint.h"

namespace stowsim::apps {

/// Writes the plot of `history` to `path` atomically, marking `best_epoch`
/// (model::BestEpoch; 0: no mark); nothing for an empty history.
void WriteTrainingPlot(const std::string& path, const std::vector<model::EpochStats>& history,
                       int best_epoch);

}  // namespace stowsim::apps
