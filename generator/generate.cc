#include "generator/generate.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>

#include "core/errors.h"
#include "generator/episode_builder.h"
#include "sim/scene_config.h"

namespace stowsim::generator {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  }
  return buf;
}

/// A one-line progress bar on stderr: redrawn in place on a terminal, a line
/// per 10 % otherwise (logs, CI, Slurm).
class Progress {
 public:
  Progress(uint64_t total, bool enabled) : total_(total), enabled_(enabled), tty_(isatty(2) != 0) {}
  void Update(uint64_t done, double elapsed_s) {
    if (!enabled_ || total_ == 0) return;
    const double rate = elapsed_s > 0 ? done / elapsed_s : 0;
    const double eta = rate > 0 ? (total_ - done) / rate : NAN;
    const int width = 30;
    const int filled = static_cast<int>(width * done / total_);
    const int decile = static_cast<int>(10 * done / total_);
    if (!tty_ && decile == last_decile_ && done != total_) return;
    last_decile_ = decile;
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "%s[%s] %llu/%llu episodes  %.2f eps/s  ETA %s%s", tty_ ? "\r" : "",
                 bar.c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_), rate, FormatDuration(eta).c_str(),
                 tty_ ? "   " : "\n");
    if (tty_ && done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  uint64_t total_;
  bool enabled_, tty_;
  int last_decile_ = -1;
};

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

}  // namespace

DatasetSummary Summarize(const std::vector<EpisodeSummary>& episodes) {
  DatasetSummary d;
  d.episodes = static_cast<int>(episodes.size());
  if (episodes.empty()) return d;
  for (const EpisodeSummary& e : episodes) {
    ++d.strategies[validator::StrategyName(e.strategy)];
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

DatasetSummary RunGenerate(const GenerateOptions& o) {
  const sim::SceneConfig config = sim::LoadSceneConfig(o.config_path);
  if (o.episodes == 0) ThrowInputError("--episodes", "episodes", "0", "must be >= 1");
  const int shard_count =
      o.shard_count > 0
          ? o.shard_count
          : static_cast<int>((o.episodes + o.episodes_per_shard - 1) / o.episodes_per_shard);
  if (static_cast<uint64_t>(shard_count) > o.episodes) {
    ThrowInputError("--shard", "N", std::to_string(shard_count), "must be <= --episodes");
  }
  if (o.only_shard >= shard_count) {
    ThrowInputError("--shard", "i", std::to_string(o.only_shard),
                    "must be < N = " + std::to_string(shard_count));
  }
  EpisodeRecipe recipe;
  recipe.config = &config;
  recipe.blade = LoadBladeSpec(sim::StowsimRoot() + "/assets/blade.urdf");
  recipe.perceive = o.perceive;
  recipe.replay = o.replay;
  if (o.replay) {
    recipe.replay_config = validator::LoadReplayConfig(
        o.replay_config_path.empty() ? sim::StowsimRoot() + "/config/replay.yaml"
                                     : o.replay_config_path);
  }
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
  uint64_t to_generate = 0;
  for (int s : shards) {
    if (!fs::exists(fs::path(o.out_dir) / ShardFileName(s, shard_count)))
      to_generate += first_of(s + 1) - first_of(s);
  }

  std::vector<EpisodeSummary> all;
  Progress progress(to_generate, o.progress);
  const auto start = Clock::now();
  std::atomic<uint64_t> done{0};
  DatasetSummary summary;
  int replayed = 0;
  std::map<std::string, int> replay_failures;
  for (int s : shards) {
    const std::string path = (fs::path(o.out_dir) / ShardFileName(s, shard_count)).string();
    if (fs::exists(path)) {
      const std::vector<EpisodeSummary> existing = ReadShardSummary(path);
      all.insert(all.end(), existing.begin(), existing.end());
      continue;
    }
    // Temporaries of this shard are left by killed runs (another machine never
    // writes this shard): clear them.
    const std::string suffix = "-" + ShardFileName(s, shard_count);
    for (const auto& entry : fs::directory_iterator(o.out_dir)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(".tmp-", 0) == 0 && name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        fs::remove(entry.path());
      }
    }
    const uint64_t first = first_of(s), last = first_of(s + 1);
    std::vector<Episode> episodes(last - first);
    std::atomic<uint64_t> next{first};
    std::mutex error_mutex;
    std::string error;
    const auto worker = [&] {
      try {
        sim::Renderer renderer(config.intrinsics.width, config.intrinsics.height);
        for (uint64_t i = next++; i < last; i = next++) {
          episodes[i - first] = BuildEpisode(recipe, i, EpisodeSeed(o.seed, i), &renderer);
          ++done;
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
        next = last;
      }
    };
    const int threads = std::max(1, std::min<int>(o.threads, static_cast<int>(last - first)));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    // The calling thread works too and reports progress between episodes.
    std::thread reporter([&] {
      while (done < to_generate && next < last) {
        progress.Update(done, std::chrono::duration<double>(Clock::now() - start).count());
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
      }
    });
    worker();
    for (auto& t : pool) t.join();
    reporter.join();
    if (!error.empty()) throw std::runtime_error("episode generation failed: " + error);
    info.shard_index = s;
    info.first_episode = first;
    WriteShard(path, info, episodes);
    progress.Update(done, std::chrono::duration<double>(Clock::now() - start).count());
    for (const Episode& ep : episodes) {
      all.push_back(SummaryOf(ep));
      if (!ep.replay) continue;
      ++replayed;
      if (!ep.replay->success()) ++replay_failures[validator::VerdictName(ep.replay->verdict)];
    }
  }
  summary = Summarize(all);
  summary.shards = static_cast<int>(shards.size());
  summary.generated = static_cast<int>(done.load());
  summary.replayed = replayed;
  summary.replay_failures = replay_failures;
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

DatasetSummary InspectDataset(const std::string& dir) {
  const std::vector<std::string> shards = ListShards(dir);
  if (shards.empty())
    ThrowInputError(dir, "shards", "none", "no complete shard-*-of-*.h5 file in the directory");
  std::vector<EpisodeSummary> all;
  for (const std::string& path : shards) {
    const std::vector<EpisodeSummary> part = ReadShardSummary(path);
    all.insert(all.end(), part.begin(), part.end());
  }
  DatasetSummary d = Summarize(all);
  d.shards = static_cast<int>(shards.size());
  return d;
}

}  // namespace stowsim::generator
