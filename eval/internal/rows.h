#pragma once
/// @file The rows of an evaluation and where their placements come from: the
/// built-in Production and Oracle rows (eval/evaluate.h) and the methods'
/// prediction files.

#include <vector>

#include "core/blade.h"
#include "eval/evaluation.h"
#include "io/episode.h"
#include "io/predictions.h"

namespace stowsim::eval::internal {

/// The table row of a built-in `kind` (name, K, candidates, source), with no
/// scenes yet. `k` and `oracle_candidates` are the Oracle's K and candidates.
EvaluatedMethod BuiltInRow(RowKind kind, int k, int oracle_candidates);

/// The `inputs` and `inference_ms` of a method's row from its prediction files
/// (at most one per dataset): the distinct non-empty `inputs` texts in file
/// order joined with "; ", and the mean of the known inference times weighted
/// by each file's episode count (NaN when no file with episodes states one).
void DescribeFileRow(const std::vector<const io::PredictionFile*>& files, EvaluatedMethod* row);

/// The placements one row offers for one episode, in the bin frame B.
struct MethodPlacements {
  bool missing = false;  ///< the row has no prediction for the episode
  std::vector<BladePlacement> top_k, candidates;
};

/// Production: the executed critical pose as the top-1 and only candidate.
MethodPlacements ProductionPlacements(const io::Episode& ep);

/// Oracle: the `k` lowest-cost lines of the episode's strategy in its true
/// affordance set (ties by set order); candidates up to `max_candidates`
/// lines round-robin over the modes (ascending label, noise last; each mode in
/// ascending cost).
MethodPlacements OraclePlacements(const io::Episode& ep, int k, int max_candidates);

/// A file's prediction for the episode; nullptr: missing.
MethodPlacements FilePlacements(const io::EpisodePrediction* p);

}  // namespace stowsim::eval::internal
