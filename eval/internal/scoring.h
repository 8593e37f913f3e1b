#pragma once
/// @file Per-episode scoring: every row's placements of one episode costed
/// against the reconstructed and the true meshes, with the replay verdicts.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/evaluate.h"
#include "eval/evaluation.h"
#include "eval/internal/rows.h"
#include "io/episode.h"

namespace stowsim::eval::internal {

/// One row as the scorer sees it.
struct ScoredRow {
  RowKind kind = RowKind::kFile;
  std::string name;  ///< the key of EvaluateOptions::replay
  /// kFile: the row's predictions for the dataset being scored, by episode;
  /// nullptr: the row has no file for it (every episode missing).
  const std::map<uint64_t, const io::EpisodePrediction*>* predictions = nullptr;
};

/// Everything computed for one episode.
struct EpisodeResult {
  std::vector<std::array<validator::SceneMetrics, kNumCostAgainst>> methods;  ///< per row
  std::vector<GalleryBlade> gallery_blades;  ///< of the gallery row, if asked for
};

/// The replay verdicts of one row on one episode. Production: its stored
/// outcome (top-1 = best-of, K = 1). Verdicts supplied in options.replay
/// replace it. Otherwise, with options.replay_config, every row but
/// Production replays its top kReplayTopK placements in physics, each expanded
/// into the episode's strategy trajectory.
struct RowReplay {
  std::optional<bool> top1, best_of;
  std::vector<std::optional<bool>> replayed;  ///< per replayed top placement, best first
};
/// `true_field`: the episode's cost field on the true meshes (the trajectory
/// builder's, validator/trajectory.h).
RowReplay ReplayRow(const ScoredRow& row, const MethodPlacements& p, const io::Episode& ep,
                    const EpisodeKey& key, const validator::CostField& true_field,
                    const BladeSpec& blade, const EvaluateOptions& options);

/// Scores every row on `ep` (episode of dataset `key.first`). `gallery_row`:
/// the row whose top blades go to EpisodeResult::gallery_blades; -1: none.
/// Throws what the replay throws for a placement it cannot expand.
EpisodeResult ScoreEpisode(const io::Episode& ep, const EpisodeKey& key,
                           const std::vector<ScoredRow>& rows, int gallery_row,
                           const BladeSpec& blade, const EvaluateOptions& options);

}  // namespace stowsim::eval::internal
