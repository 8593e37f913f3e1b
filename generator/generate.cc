#include "generator/generate.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "generator/episode_builder.h"
#include "generator/internal/in_order_writer.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"

namespace stowsim::generator {
namespace {

namespace fs = std::filesystem;

/// A complete shard found where this run would write one must be this run's:
/// one of another seed, dataset size, family text or data version would mix
/// two datasets in one directory. Throws InputError naming the shard.
void CheckResumable(const std::string& path, const ShardInfo& found, const ShardInfo& run,
                    const std::string& config_path) {
  const std::string advice = " (a shard of another run: use another --out or remove it)";
  if (found.data_version != run.data_version) {
    ThrowInputError(path, "data_version", std::to_string(found.data_version),
                    "differs from this stowsim's " + std::to_string(run.data_version) + advice);
  }
  if (found.base_seed != run.base_seed) {
    ThrowInputError(path, "base_seed", std::to_string(found.base_seed),
                    "differs from this run's --seed " + std::to_string(run.base_seed) + advice);
  }
  if (found.episodes_total != run.episodes_total) {
    ThrowInputError(
        path, "episodes_total", std::to_string(found.episodes_total),
        "differs from this run's --episodes " + std::to_string(run.episodes_total) + advice);
  }
  if (found.config_yaml != run.config_yaml) {
    ThrowInputError(path, "config_yaml", "(family " + found.family + ")",
                    "differs from the text of this run's --config " + config_path + advice);
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

EpisodeSummary SummaryOf(const Episode& ep) {
  EpisodeSummary s;
  s.index = ep.index;
  s.seed = ep.seed;
  s.strategy = ep.strategy;
  s.gcu = ep.scene.gcu;
  s.production_cost = ep.production_cost;
  s.items = static_cast<int>(ep.scene.items.size());
  s.affordances = static_cast<int>(ep.affordances.size());
  int modes = 0;
  for (const Affordance& a : ep.affordances) modes = std::max(modes, a.mode + 1);
  s.modes = modes;
  s.rejections = ep.scene.rejections.Total();
  s.content_hash = ep.content_hash;
  return s;
}

/// The process's peak resident set size in MB (VmHWM), 0 where /proc is absent.
double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;  // kB
  }
  return 0;
}

/// Resets VmHWM to the current resident set (Linux >= 4.0: "5" written to
/// /proc/self/clear_refs); false where that is not possible.
bool ResetPeakRss() {
  std::ofstream clear_refs("/proc/self/clear_refs");
  if (!clear_refs) return false;
  clear_refs << "5" << std::flush;
  return static_cast<bool>(clear_refs);
}

}  // namespace

DatasetSummary Summarize(const std::vector<EpisodeSummary>& episodes) {
  DatasetSummary d;
  d.episodes = static_cast<int>(episodes.size());
  if (episodes.empty()) return d;
  for (const EpisodeSummary& e : episodes) {
    ++d.strategies[Name(e.strategy)];
    ++d.gcu_histogram[std::clamp(static_cast<int>(e.gcu * 10), 0, 9)];
    d.rejections += e.rejections;
    d.mean_production_cost += e.production_cost;
    d.production_valid += e.production_cost < 1.0 ? 1 : 0;
    d.mean_modes += e.modes;
    d.mean_affordances += e.affordances;
    d.mean_items += e.items;
  }
  const double n = d.episodes;
  d.mean_production_cost /= n;
  d.production_valid /= n;
  d.mean_modes /= n;
  d.mean_affordances /= n;
  d.mean_items /= n;
  return d;
}

std::string FormatSummary(const DatasetSummary& d) {
  std::ostringstream out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d episodes in %d shard(s)", d.episodes, d.shards);
  out << buf;
  if (!d.data_versions.empty()) {
    out << (d.data_versions.size() == 1 ? ", data version " : ", mixed data versions ");
    const char* separator = "";
    for (const auto& [version, shards] : d.data_versions) {
      out << separator << version;
      if (d.data_versions.size() > 1) out << " (" << shards << " shard(s))";
      separator = ", ";
    }
  }
  if (d.generated > 0) {
    std::snprintf(buf, sizeof buf, "; generated %d in %s (%.2f episodes/s)", d.generated,
                  FormatDuration(d.seconds).c_str(), d.seconds > 0 ? d.generated / d.seconds : 0.0);
    out << buf;
  }
  out << "\n  strategy mix:";
  for (const char* name : {"Direct", "Corner", "Wall"}) {
    const auto it = d.strategies.find(name);
    const int count = it == d.strategies.end() ? 0 : it->second;
    std::snprintf(buf, sizeof buf, " %s %.0f %% (%d)", name,
                  d.episodes ? 100.0 * count / d.episodes : 0.0, count);
    out << buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "\n  production: mean C_total %.2f, valid (C_total < 1) %.0f %%\n  true affordance set: %.1f "
      "valid lines and %.2f modes per scene (DBSCAN eps 3 cm, min 5)\n  items per scene %.1f; "
      "scene "
      "rejections %d (%.1f %% of attempts)\n  GCU histogram (10 %% bins):",
      d.mean_production_cost, 100 * d.production_valid, d.mean_affordances, d.mean_modes,
      d.mean_items, d.rejections,
      d.episodes ? 100.0 * d.rejections / (d.rejections + d.episodes) : 0.0);
  out << buf;
  for (int b = 0; b < 10; ++b) {
    if (d.gcu_histogram[b] == 0) continue;
    std::snprintf(buf, sizeof buf, " [%d-%d %%] %d", 10 * b, 10 * b + 10, d.gcu_histogram[b]);
    out << buf;
  }
  out << "\n";
  if (!d.rejection_reasons.empty()) {
    out << "  rejected scene attempts by reason (generated episodes):";
    const char* separator = " ";
    for (const auto& [reason, count] : d.rejection_reasons) {
      out << separator << reason << " " << count;
      separator = "; ";
    }
    out << "\n";
  }
  if (d.generated > 0 && d.peak_rss_mb > 0) {
    if (d.peak_rss_last_mb > 0) {
      std::snprintf(buf, sizeof buf,
                    "  memory: peak RSS %.0f MB over the first tenth of the shards, %.0f MB over "
                    "the last tenth (%+.1f %%), %.0f MB over the whole run\n",
                    d.peak_rss_first_mb, d.peak_rss_last_mb,
                    100.0 * (d.peak_rss_last_mb / d.peak_rss_first_mb - 1.0), d.peak_rss_mb);
    } else {
      std::snprintf(buf, sizeof buf, "  memory: peak RSS %.0f MB\n", d.peak_rss_mb);
    }
    out << buf;
  }
  if (d.replayed > 0) {
    int failed = 0;
    for (const auto& [reason, count] : d.replay_failures) failed += count;
    std::snprintf(buf, sizeof buf,
                  "  physics replay of the production trajectory (generated episodes): %d/%d "
                  "succeeded; %d challenging",
                  d.replayed - failed, d.replayed, failed);
    out << buf;
    for (const auto& [reason, count] : d.replay_failures) out << "; " << reason << " " << count;
    out << "\n";
  }
  return out.str();
}

void GenerateOptions::Validate() const {
  if (episodes == 0) ThrowInputError("--episodes", "episodes", "0", "must be >= 1");
  if (threads < 1) ThrowInputError("--threads", "threads", std::to_string(threads), "must be >= 1");
  if (shard_count < 0) {
    ThrowInputError("--shard", "N", std::to_string(shard_count), "must be >= 1");
  }
  if (shard_count == 0 && episodes_per_shard < 1) {
    ThrowInputError("--episodes-per-shard", "episodes_per_shard",
                    std::to_string(episodes_per_shard), "must be >= 1");
  }
  const int count = ShardCount();
  if (static_cast<uint64_t>(count) > episodes) {
    ThrowInputError("--shard", "N", std::to_string(count), "must be <= --episodes");
  }
  if (only_shard >= count) {
    ThrowInputError("--shard", "i", std::to_string(only_shard),
                    "must be < N = " + std::to_string(count));
  }
  if (out_dir.empty()) ThrowInputError("--out", "out_dir", "\"\"", "must name a directory");
}

int GenerateOptions::ShardCount() const {
  if (shard_count > 0) return shard_count;
  if (episodes_per_shard < 1) return 0;
  return static_cast<int>((episodes + episodes_per_shard - 1) / episodes_per_shard);
}

DatasetSummary RunGenerate(const GenerateOptions& o) {
  const sim::SceneConfig config = sim::LoadSceneConfig(o.config_path);
  o.Validate();
  const int shard_count = o.ShardCount();
  const EpisodeRecipe recipe = RecipeFor(config, o.perceive, o.replay, o.replay_config_path);
  fs::create_directories(o.out_dir);

  ShardInfo info;
  info.family = config.name;
  info.config_yaml = ReadText(o.config_path);
  info.base_seed = o.seed;
  info.shard_count = shard_count;
  info.episodes_total = o.episodes;

  std::vector<int> shards;
  for (int s = 0; s < shard_count; ++s) {
    if (o.only_shard < 0 || s == o.only_shard) shards.push_back(s);
  }
  const auto first_of = [&](int s) { return static_cast<uint64_t>(s) * o.episodes / shard_count; };
  // Complete shards are read, not generated; the others are generated by one
  // pool of workers over all their episodes, so no worker waits at a shard's
  // end for the last episode or the commit. Each shard is opened when its
  // first episode is written and committed (renamed to its final name) when
  // its last one is, on the worker that writes.
  struct PendingShard {
    int index;
    uint64_t first, count;
    size_t begin;  // position of its first episode in the run's sequence
  };
  std::vector<EpisodeSummary> all;
  std::map<int, int> data_versions;  // shards by data version, the skipped ones and ours
  std::vector<PendingShard> pending;
  size_t total = 0;
  for (int s : shards) {
    const std::string path = (fs::path(o.out_dir) / ShardFileName(s, shard_count)).string();
    if (fs::exists(path)) {
      ShardInfo existing_info;
      const std::vector<EpisodeSummary> existing = ReadShardSummary(path, &existing_info);
      CheckResumable(path, existing_info, info, o.config_path);
      all.insert(all.end(), existing.begin(), existing.end());
      ++data_versions[existing_info.data_version];
      continue;
    }
    const uint64_t first = first_of(s), count = first_of(s + 1) - first;
    pending.push_back({s, first, count, total});
    total += count;
  }

  ProgressBar progress("generate", "episodes", total, o.progress);
  DatasetSummary summary;
  int replayed = 0;
  std::map<std::string, int> replay_failures, rejection_reasons;
  // Memory: the peak RSS over the first tenth of the generated shards (at
  // least one) and, from a reset of the peak, over the last tenth, so a long
  // run compares like with like. The peak is a maximum over transients (an
  // episode's worlds, images and meshes in flight): over the whole run it
  // keeps rising with the number of episodes without anything being retained
  // (docs/generating.md "Soak").
  double peak_rss_first_mb = 0, peak_rss_before_last_mb = 0;
  const size_t window_shards = std::max<size_t>(1, pending.size() / 10);
  const bool last_window = pending.size() >= 2 * window_shards;
  bool last_window_reset = false;
  std::vector<EpisodeTimings> timings(total);
  size_t current = 0;                   // the pending shard being written
  std::unique_ptr<ShardWriter> writer;  // open while `current` is being written
  const auto write = [&](const Episode& ep) {
    const PendingShard& shard = pending[current];
    if (!writer) {
      // Temporaries of this shard are left by killed runs (another machine
      // never writes this shard): clear them.
      const std::string suffix = "-" + ShardFileName(shard.index, shard_count);
      for (const auto& entry : fs::directory_iterator(o.out_dir)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(".tmp-", 0) == 0 && name.size() > suffix.size() &&
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
          fs::remove(entry.path());
        }
      }
      ShardInfo shard_info = info;
      shard_info.shard_index = shard.index;
      shard_info.first_episode = shard.first;
      writer = std::make_unique<ShardWriter>(
          (fs::path(o.out_dir) / ShardFileName(shard.index, shard_count)).string(), shard_info,
          shard.count);
    }
    writer->Append(ep);
    all.push_back(SummaryOf(ep));
    for (const auto& [reason, n] : ep.scene.rejections.by_reason) rejection_reasons[reason] += n;
    if (ep.replay) {
      ++replayed;
      if (!ep.replay->success()) ++replay_failures[Name(ep.replay->verdict)];
    }
    if (ep.index + 1 < shard.first + shard.count) return;  // not the shard's last episode
    writer->Commit();
    writer.reset();
    ++current;  // now the number of shards committed
    if (current == window_shards) peak_rss_first_mb = PeakRssMb();
    if (last_window && current == pending.size() - window_shards) {
      peak_rss_before_last_mb = PeakRssMb();
      last_window_reset = ResetPeakRss();
    }
  };
  // The reorder window: finished episodes may run up to two per worker ahead
  // of the next one to write (generator/internal/in_order_writer.h).
  const size_t workers = static_cast<size_t>(ParallelWorkers(total, o.threads));
  internal::InOrderWriter in_order(write, 2 * workers);
  // One renderer per worker thread, made on that thread (an OSMesa context is
  // not thread-safe) and kept for the whole run.
  std::vector<std::unique_ptr<sim::Renderer>> renderers(workers);
  // The pending shard holding position k of the run: the last one beginning at or before k.
  const auto shard_at = [&](size_t k) -> const PendingShard& {
    return *(std::upper_bound(pending.begin(), pending.end(), k,
                              [](size_t at, const PendingShard& p) { return at < p.begin; }) -
             1);
  };
  if (total > 0) {
    ParallelFor(total, o.threads, [&](size_t k, int worker) {
      std::unique_ptr<sim::Renderer>& renderer = renderers[worker];
      const PendingShard& shard = shard_at(k);
      const uint64_t i = shard.first + (k - shard.begin);
      Episode episode;
      try {
        if (!renderer) {
          renderer =
              std::make_unique<sim::Renderer>(config.intrinsics.width, config.intrinsics.height);
        }
        episode = BuildEpisode(recipe, i, EpisodeSeed(o.seed, i), renderer.get(), &timings[k]);
      } catch (const InputError&) {
        in_order.Abandon();  // no one may wait for this episode
        throw;               // names its file, field, value and rule already; the CLI exits with 2
      } catch (const std::exception& e) {
        in_order.Abandon();
        throw std::runtime_error("episode generation failed at episode " + std::to_string(i) +
                                 ": " + e.what());
      }
      in_order.Finished(k, std::move(episode));
      progress.Advance();
    });
  }
  EpisodeTimings stage_cpu;  // summed over the generated episodes
  for (const EpisodeTimings& t : timings) stage_cpu.Add(t);
  const double write_seconds = in_order.seconds();
  const int generated = static_cast<int>(total);
  progress.Finish();
  std::sort(all.begin(), all.end(),
            [](const EpisodeSummary& a, const EpisodeSummary& b) { return a.index < b.index; });
  summary = Summarize(all);
  summary.stage_cpu = stage_cpu;
  summary.write_seconds = write_seconds;
  summary.shards = static_cast<int>(shards.size());
  if (!pending.empty()) data_versions[info.data_version] += static_cast<int>(pending.size());
  summary.data_versions = data_versions;
  summary.generated = generated;
  summary.replayed = replayed;
  summary.replay_failures = replay_failures;
  summary.rejection_reasons = rejection_reasons;
  summary.peak_rss_first_mb = peak_rss_first_mb;
  if (generated > 0) {
    const double end_mb = PeakRssMb();
    summary.peak_rss_mb = std::max(end_mb, peak_rss_before_last_mb);
    if (last_window_reset) summary.peak_rss_last_mb = end_mb;
  }
  summary.seconds = progress.elapsed_s();
  return summary;
}

DatasetSummary InspectDataset(const std::string& dir) {
  const DatasetIndex index = OpenDatasets({dir});
  std::vector<EpisodeSummary> all;
  std::map<int, int> data_versions;
  for (const DatasetIndex::Shard& shard : index.shards) {
    all.insert(all.end(), shard.episodes.begin(), shard.episodes.end());
    ++data_versions[shard.info.data_version];
  }
  DatasetSummary d = Summarize(all);
  d.shards = static_cast<int>(index.shards.size());
  d.data_versions = data_versions;
  return d;
}

}  // namespace stowsim::generator
