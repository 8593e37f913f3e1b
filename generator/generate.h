#pragma once
/// @file `stowsim generate`: episodes into sharded HDF5, resumable, shardable
/// across machines, deterministic across runs and thread counts.
///
/// A dataset of E episodes in N shards: shard s holds episodes
/// [s*E/N, (s+1)*E/N) (integer division); episode i has seed
/// EpisodeSeed(base_seed, i). A shard whose final file exists is complete and
/// is skipped on a rerun; a killed run leaves only temporary files (".tmp-*"),
/// which are ignored and overwritten.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/option_checks.h"
#include "generator/episode_builder.h"
#include "io/dataset.h"

namespace stowsim::generator {

struct GenerateOptions {
  std::string config_path;
  uint64_t episodes = 0;
  std::string out_dir;
  uint64_t seed = 0;
  int shard_count = 0;  ///< 0: ceil(episodes / episodes_per_shard)
  int only_shard = -1;  ///< >= 0: produce just this shard (machine i of N)
  int episodes_per_shard = 50;
  int threads = 1;
  bool progress = true;  ///< progress bar on stderr
  bool perceive = true;  ///< store perception (reconstruction + voxels) with every episode
  bool replay =
      true;  ///< replay every production trajectory in physics (stored as the replay/ group)
  std::string replay_config_path;  ///< empty: config/replay.yaml of the stowsim tree

  /// The number of shards: shard_count, or ceil(episodes / episodes_per_shard).
  int ShardCount() const;
};

/// The options that cannot run, named by flag ("--episodes = 0, must be >=
/// 1"): no episodes, threads < 1, shard_count < 0, episodes_per_shard < 1
/// (when shard_count is 0), more shards than episodes, only_shard >= the
/// shard count, an empty out_dir. RunGenerate throws InputError "command
/// line: <the first>" before any work.
OptionChecks CheckGenerateOptions(const GenerateOptions& options);

/// Aggregates over episodes (what generate prints at the end and inspect prints).
struct DatasetSummary {
  int episodes = 0;
  int shards = 0;
  std::map<int, int> data_versions;  ///< shards by io::ShardInfo::data_version
  std::map<std::string, int> strategies;
  std::vector<int> gcu_histogram = std::vector<int>(10, 0);  ///< bins of 10 % GCU
  int rejections = 0;                                        ///< scene attempts thrown away
  double mean_production_cost = 0;
  double production_valid = 0;  ///< fraction with C_total < 1
  double mean_modes = 0;
  double mean_affordances = 0;
  double mean_items = 0;
  double seconds = 0;  ///< wall time spent generating (generate only)
  int generated = 0;   ///< episodes generated in this run (not skipped)
  int replayed = 0;    ///< generated episodes whose production trajectory was replayed
  std::map<std::string, int> replay_failures;  ///< by verdict name: the "challenging" ones
  /// Generate only: scene attempts thrown away, by reason (sim::RejectionCounts).
  std::map<std::string, int> rejection_reasons;
  /// Generate only: the process's peak resident memory (MB, Linux VmHWM; 0
  /// elsewhere) over the first tenth of the generated shards (at least one),
  /// over the last tenth (0 with fewer than two such tenths, or where the
  /// peak cannot be reset), and over the whole run, so a long run shows
  /// whether memory grows.
  double peak_rss_first_mb = 0;
  double peak_rss_last_mb = 0;
  double peak_rss_mb = 0;
  /// Generate only: thread CPU seconds per stage summed over the generated
  /// episodes, and the wall seconds spent writing shards.
  EpisodeTimings stage_cpu;
  double write_seconds = 0;
};

DatasetSummary Summarize(const std::vector<io::EpisodeSummary>& episodes);
std::string FormatSummary(const DatasetSummary& summary);

/// Runs the generation. Throws InputError on a bad config or options (before
/// any work starts), and passes on the InputError of an episode (e.g. a bad
/// replay config value met while replaying) with its type and message.
DatasetSummary RunGenerate(const GenerateOptions& options);

/// Summary of every complete shard in `dir` (`stowsim inspect`). Throws
/// InputError as OpenDatasets.
DatasetSummary InspectDataset(const std::string& dir);

}  // namespace stowsim::generator
