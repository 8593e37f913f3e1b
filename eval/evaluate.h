#pragma once
/// @file `stowsim evaluate`: scores prediction files and two built-in rows on
/// test datasets with the paper's protocol (DESIGN.md §6, docs/metrics.md).
///
/// For every episode of every dataset and every method, the ranked top-K
/// placements and the candidates are scored with validator::EvaluateCost under
/// the episode's strategy against the reconstructed meshes
/// (CostGeometryFromPerception, the paper's protocol) and the true meshes
/// (validator::CostGeometryFromScene). Built-in rows (RowKind):
///   Production  the episode's executed critical pose, as a K = 1 prediction
///               and the only candidate;
///   Oracle      the true affordance set of the episode's strategy: top-K =
///               the K lowest-cost lines (ties by set order); candidates = up
///               to 100 lines taken round-robin over the DBSCAN modes (each
///               mode in ascending cost; noise lines last).
/// A file row's `inputs` and `inference_ms` are its files' (for several
/// datasets: their distinct `inputs` joined with "; " and the episode-weighted
/// mean of the known times); the built-in rows state their inputs, and no time.
/// Splits: main (episodes of every dataset whose family is not test_shift),
/// high_clutter (main episodes with GCU > 0.5), shifted (family test_shift),
/// challenging (episodes whose stored production replay outcome, Episode::replay,
/// is a failure; or the caller's EvaluateOptions::challenging set instead).
/// The Production row carries the stored replay verdict as its replay columns.
/// A file row whose files have `blade_occupancy` gets per-scene voxel IoUs
/// (EvaluatedMethod::iou_gt against the episode's perception blade channel,
/// ::iou_teacher against the row its files' `teacher` names), for the
/// report's Distillation table.
///
/// Every statistic of the tables gets a 95 % bootstrap interval over scenes
/// (EvaluateOptions::bootstrap, AddBootstrapIntervals).
///
/// Deterministic: the same inputs give the same Evaluation whatever `threads` is.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/option_checks.h"
#include "eval/evaluation.h"
#include "io/predictions.h"
#include "validator/replay.h"

namespace stowsim::eval {

/// How many of a row's top placements the physics replay runs: the replay
/// columns are the top-1 verdict and "best of" this many.
constexpr int kReplayTopK = 5;

/// (dataset index in EvaluateOptions::data_dirs, episode index).
using EpisodeKey = std::pair<int, uint64_t>;

/// Replay verdicts of one method on one episode (from the replay engine).
struct ReplayVerdicts {
  std::optional<bool> top1;       ///< the top-1 placement succeeded
  std::optional<bool> best_of_5;  ///< some of the top kReplayTopK succeeded
};

struct EvaluateOptions {
  std::vector<std::string> data_dirs;  ///< test datasets (need perception: `stowsim voxelize`)
  int k = 5;                           ///< every prediction file must have this K
  int threads = 1;                     ///< worker threads for the cost evaluation
  bool allow_missing = false;  ///< count episodes a file misses as failures instead of refusing
  /// Score datasets (or shards of one dataset) of different data versions
  /// (io::kDataVersion) together, with a note, instead of refusing them.
  bool allow_mixed_versions = false;
  int gallery = 6;                        ///< gallery scenes (spread evenly over the main split)
  bool production = true, oracle = true;  ///< the built-in rows
  int oracle_candidates = 100;
  /// Overrides the challenging split: the episodes whose production trajectory
  /// failed in replay. nullopt: taken from the episodes' stored replay outcomes.
  std::optional<std::set<EpisodeKey>> challenging;
  /// Replay verdicts by method name, then episode (optional columns).
  std::map<std::string, std::map<EpisodeKey, ReplayVerdicts>> replay;
  /// When set, every row but Production (which keeps its stored outcome) has
  /// its top kReplayTopK placements replayed in physics (validator/replay.h),
  /// each expanded into the episode's strategy trajectory: the top-1 and
  /// best-of-kReplayTopK replay columns. Verdicts supplied in `replay` take
  /// precedence.
  std::optional<validator::ReplayConfig> replay_config;
  bool progress = false;  ///< a progress bar per dataset on stderr
  /// Bootstrap intervals of every table statistic (AddBootstrapIntervals,
  /// eval/evaluation.h): resamples (0: none) and their seed.
  int bootstrap = 1000;
  uint64_t bootstrap_seed = 0;
};

/// The options that cannot run, named by flag ("--k = 0, must be in [1,
/// 100]"): no dataset, k outside [1, 100], threads < 1, gallery < 0, bootstrap
/// outside [0, 100000]; none for valid options.
OptionChecks CheckEvaluateOptions(const EvaluateOptions& options);

/// Checks `options` and every prediction file against the datasets, then
/// scores. `sources[i]` names the file predictions[i] came from (used in error
/// messages). A prediction file is matched to the dataset whose episodes its
/// content hashes agree with (with one dataset, files without hashes match
/// it); files with the same method name form one row. Throws InputError
/// ("file: field = value, rule") for: no dataset, a directory
/// io::OpenDatasets refuses (missing, or without a complete shard), an
/// episode without perception, a file whose k differs from options.k, an
/// episode the dataset does not have, a content hash that disagrees, a file
/// that matches no dataset or several, a file whose method is named like a
/// built-in row, two files of one method for one dataset, two files of one
/// method that name different teachers, and an episode no
/// file of a method covers (unless allow_missing, which reports them in
/// Evaluation::notes and scores them as failures). Datasets, or shards of one
/// dataset, of different data versions are refused before any other check
/// of the files (io::CheckDataVersions) unless allow_mixed_versions,
/// which puts a note saying which versions are mixed first in
/// Evaluation::notes.
Evaluation Evaluate(const EvaluateOptions& options,
                    const std::vector<io::PredictionFile>& predictions,
                    const std::vector<std::string>& sources);

/// A prediction file named as `stowsim evaluate --pred` names it.
struct LabelledPath {
  std::string label, path;  ///< label "" = the file's own method name
};

/// "FILE" or "LABEL=FILE": a path that exists is a path even with an "=" in
/// it; otherwise the text before the first "=" is the label, which then names
/// the file's row instead of its method. Throws InputError("command line",
/// "--pred", …) for an empty label or path.
LabelledPath SplitLabel(const std::string& pred);

/// The prediction files of `preds` (each as SplitLabel reads it), each
/// labelled, read with io::ReadPredictions; `paths` gets their paths (the
/// `sources` of Evaluate).
std::vector<io::PredictionFile> ReadLabelledPredictions(const std::vector<std::string>& preds,
                                                        std::vector<std::string>* paths);

}  // namespace stowsim::eval
