#include "eval/internal/splits.h"

#include <algorithm>
#include <string>

namespace stowsim::eval::internal {

std::vector<Split> MakeSplits(const std::vector<EvaluatedScene>& scenes,
                              const std::vector<std::optional<bool>>& production_failed,
                              const std::optional<std::set<EpisodeKey>>& challenging) {
  const int n = static_cast<int>(scenes.size());
  Split main{"main", "every episode of the datasets whose family is not test_shift", {}, ""};
  Split clutter{"high_clutter", "main-split episodes with GCU > 0.5", {}, ""};
  Split shifted{"shifted", "every episode of the datasets whose family is test_shift", {}, ""};
  Split hard{
      "challenging", "episodes whose production trajectory failed in physics replay", {}, ""};
  int replayed = 0;  // scenes with a stored production replay outcome
  for (int i = 0; i < n; ++i) {
    const EvaluatedScene& s = scenes[i];
    if (s.family == kShiftFamily) {
      shifted.scenes.push_back(i);
    } else {
      main.scenes.push_back(i);
      if (s.gcu > kHighClutterGcu) clutter.scenes.push_back(i);
    }
    const bool failed = challenging ? challenging->count({s.dataset, s.episode}) > 0
                                    : production_failed[i].value_or(false);
    if (failed) hard.scenes.push_back(i);
    if (production_failed[i]) ++replayed;
  }
  if (main.scenes.empty()) main.note = "no dataset of a main-test family was given";
  if (clutter.scenes.empty()) clutter.note = "no main-split episode has GCU > 0.5";
  if (shifted.scenes.empty()) shifted.note = "no --data dataset has family test_shift";
  if (challenging) {
    hard.description += " (as supplied by the caller)";
    if (hard.scenes.empty())
      hard.note = "no supplied production failure is among the evaluated episodes";
  } else if (replayed == 0) {
    hard.note =
        "not available: no episode stores a production replay outcome (datasets generated "
        "with --no-replay or before replay existed)";
  } else {
    if (replayed < n) {
      hard.note = std::to_string(n - replayed) + " of " + std::to_string(n) +
                  " episodes store no production replay outcome and are left out";
    }
    if (hard.scenes.empty()) {
      hard.note +=
          std::string(hard.note.empty() ? "" : "; ") + "no production trajectory failed in replay";
    }
  }
  return {main, clutter, shifted, hard};
}

std::vector<EpisodeKey> GalleryKeys(const std::vector<TestDataset>& datasets, int count) {
  std::vector<EpisodeKey> main, all, keys;
  for (size_t d = 0; d < datasets.size(); ++d) {
    for (const auto& [index, summary] : datasets[d].episodes) {
      all.push_back({static_cast<int>(d), index});
      if (datasets[d].family != kShiftFamily) main.push_back(all.back());
    }
  }
  const std::vector<EpisodeKey>& from = main.empty() ? all : main;
  const int g = std::min<int>(count, static_cast<int>(from.size()));
  for (int i = 0; i < g; ++i) keys.push_back(from[(2 * i + 1) * from.size() / (2 * g)]);
  return keys;
}

}  // namespace stowsim::eval::internal
