#pragma once
// The training curves of `stowsim train` as a PNG (OpenCV): train and
// validation loss on the left axis, validation blade Dice and IoU on the right.

#include <string>
#include <vector>

#include "model/checkpoint.h"

namespace stowsim::apps {

/// Writes the plot of `history` to `path` atomically; nothing for an empty history.
void WriteTrainingPlot(const std::string& path, const std::vector<model::EpochStats>& history);

}  // namespace stowsim::apps
