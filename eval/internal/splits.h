#pragma once
/// @file The splits of an evaluation (DESIGN.md §6) and the gallery's scenes.

#include <optional>
#include <set>
#include <vector>

#include "eval/evaluate.h"
#include "eval/evaluation.h"
#include "eval/internal/matching.h"

namespace stowsim::eval::internal {

/// The scene family of the shifted test set; every other family is main test.
constexpr const char* kShiftFamily = "test_shift";
/// The high-clutter split: main-split scenes with GCU above this.
constexpr double kHighClutterGcu = 0.5;

/// main, high_clutter, shifted and challenging, in that order, with a note
/// where a split is empty or partial. `production_failed[i]`: scene i's stored
/// production replay failed (nullopt: none stored). `challenging`, when set,
/// replaces the stored outcomes as the challenging split.
std::vector<Split> MakeSplits(const std::vector<EvaluatedScene>& scenes,
                              const std::vector<std::optional<bool>>& production_failed,
                              const std::optional<std::set<EpisodeKey>>& challenging);

/// `count` episodes spread evenly over the main-family episodes of `datasets`
/// (all episodes when none is main), in dataset then episode order.
std::vector<EpisodeKey> GalleryKeys(const std::vector<TestDataset>& datasets, int count);

}  // namespace stowsim::eval::internal
