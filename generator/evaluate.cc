#include "generator/evaluate.h"

#include "validator/replay.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/errors.h"
#include "generator/dataset.h"
#include "generator/perceive.h"
#include "sim/scene_config.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace stowsim::generator {
namespace {

using validator::CostAgainst;
using validator::kNumCostAgainst;

constexpr const char* kShiftFamily = "test_shift";
constexpr double kHighClutterGcu = 0.5;

/// What the datasets hold, read from the shard summaries (no images).
struct DatasetIndex {
  std::string dir;
  std::string family;
  std::vector<std::string> shards;
  std::map<uint64_t, EpisodeSummary> episodes;
};

DatasetIndex IndexDataset(const std::string& dir) {
  DatasetIndex d;
  d.dir = dir;
  d.shards = ListShards(dir);
  if (d.shards.empty()) {
    ThrowInputError(dir, "shards", "none", "no complete shard-*-of-*.h5 in the --data directory");
  }
  for (const std::string& shard : d.shards) {
    ShardInfo info;
    for (EpisodeSummary& s : ReadShardSummary(shard, &info)) d.episodes[s.index] = std::move(s);
    d.family = info.family;
  }
  return d;
}

std::string EpisodeField(uint64_t episode, const std::string& field = "") {
  return "episode " + std::to_string(episode) + (field.empty() ? "" : "." + field);
}

/// The dataset a prediction file belongs to, by its content hashes.
int MatchDataset(const PredictionFile& file, const std::string& source,
                 const std::vector<DatasetIndex>& datasets) {
  if (datasets.size() == 1) return 0;
  const EpisodePrediction* first = nullptr;
  for (const EpisodePrediction& e : file.episodes) {
    if (!e.content_hash.empty()) {
      first = &e;
      break;
    }
  }
  if (first == nullptr) {
    ThrowInputError(source, "content_hash", "(empty in every episode)",
                    "with several --data datasets every prediction needs the episode's content "
                    "hash to tell which dataset it is for");
  }
  std::vector<int> matches;
  for (size_t d = 0; d < datasets.size(); ++d) {
    const auto it = datasets[d].episodes.find(first->episode);
    if (it != datasets[d].episodes.end() && it->second.content_hash == first->content_hash) {
      matches.push_back(static_cast<int>(d));
    }
  }
  if (matches.empty()) {
    ThrowInputError(source, EpisodeField(first->episode, "content_hash"), first->content_hash,
                    "matches no episode of the --data datasets (predictions made for another "
                    "dataset?)");
  }
  if (matches.size() > 1) {
    ThrowInputError(source, EpisodeField(first->episode, "content_hash"), first->content_hash,
                    "matches episodes of several --data datasets (" + datasets[matches[0]].dir +
                        ", " + datasets[matches[1]].dir + "); give each dataset once");
  }
  return matches.front();
}

/// Refuses a file that does not fit its dataset (everything but missing episodes).
void CheckFile(const PredictionFile& file, const std::string& source, const DatasetIndex& d,
               int k) {
  if (file.k != k) {
    ThrowInputError(source, "k", std::to_string(file.k),
                    "must be " + std::to_string(k) + ", the K this evaluation asks for (--k)");
  }
  for (const EpisodePrediction& e : file.episodes) {
    const auto it = d.episodes.find(e.episode);
    if (it == d.episodes.end()) {
      ThrowInputError(source, EpisodeField(e.episode), "(unknown)",
                      "dataset " + d.dir + " has no such episode (it has " +
                          std::to_string(d.episodes.size()) + " episodes)");
    }
    if (!e.content_hash.empty() && e.content_hash != it->second.content_hash) {
      ThrowInputError(source, EpisodeField(e.episode, "content_hash"), e.content_hash,
                      "must equal the dataset's " + it->second.content_hash + " (" + d.dir +
                          "; predictions made for another dataset or an older version?)");
    }
    if (static_cast<int>(e.top_k.size()) > file.k) {
      ThrowInputError(source, EpisodeField(e.episode, "top_k"), std::to_string(e.top_k.size()),
                      "must hold at most k = " + std::to_string(file.k) + " placements");
    }
  }
}

/// The placements one method offers for one episode.
struct MethodPlacements {
  bool missing = false;
  std::vector<BladePlacement> top_k, candidates;
};

MethodPlacements FromPrediction(const EpisodePrediction* p) {
  MethodPlacements m;
  if (p == nullptr) {
    m.missing = true;
    return m;
  }
  for (const PredictedPlacement& q : p->top_k) m.top_k.push_back(q.placement);
  for (const PredictedPlacement& q : p->candidates) m.candidates.push_back(q.placement);
  return m;
}

MethodPlacements Production(const Episode& ep) {
  MethodPlacements m;
  m.top_k = {ep.critical().placement};
  m.candidates = m.top_k;
  return m;
}

MethodPlacements Oracle(const Episode& ep, int k, int max_candidates) {
  std::vector<int> lines;
  for (size_t i = 0; i < ep.affordances.size(); ++i) {
    if (ep.affordances[i].strategy == ep.strategy) lines.push_back(static_cast<int>(i));
  }
  const auto by_cost = [&ep](int a, int b) {
    const double ca = ep.affordances[a].cost, cb = ep.affordances[b].cost;
    return ca != cb ? ca < cb : a < b;
  };
  std::sort(lines.begin(), lines.end(), by_cost);
  const auto placement = [&ep](int i) {
    const Affordance& a = ep.affordances[i];
    return StraightPlacement(kRootX, a.y, a.z, a.roll, a.extension);
  };
  MethodPlacements m;
  for (int i = 0; i < std::min<int>(k, static_cast<int>(lines.size())); ++i) {
    m.top_k.push_back(placement(lines[i]));
  }
  // Modes in ascending label, noise (-1) last; each in ascending cost.
  std::map<int, std::vector<int>> modes;
  for (int i : lines) {
    const int mode = ep.affordances[i].mode;
    modes[mode < 0 ? std::numeric_limits<int>::max() : mode].push_back(i);
  }
  for (size_t round = 0; static_cast<int>(m.candidates.size()) < max_candidates; ++round) {
    bool any = false;
    for (const auto& [mode, members] : modes) {
      if (round >= members.size()) continue;
      any = true;
      if (static_cast<int>(m.candidates.size()) < max_candidates) {
        m.candidates.push_back(placement(members[round]));
      }
    }
    if (!any) break;
  }
  return m;
}

validator::RankedCost Score(const validator::CostField& field, const BladeSpec& blade,
                            const BladePlacement& placement, Strategy strategy) {
  const validator::CostBreakdown b = validator::EvaluateCost(field, blade, placement, strategy);
  return {b.total, b.violation};
}

/// Everything computed for one episode.
struct EpisodeResult {
  std::vector<std::array<validator::SceneMetrics, kNumCostAgainst>> methods;
  std::vector<validator::GalleryBlade> gallery_blades;  ///< of the gallery method
};

}  // namespace

validator::Evaluation Evaluate(const EvaluateOptions& options,
                               const std::vector<PredictionFile>& predictions,
                               const std::vector<std::string>& sources) {
  if (options.data_dirs.empty()) {
    ThrowInputError("command line", "--data", "(none)", "give at least one test dataset");
  }
  if (options.k < 1 || options.k > 100) {
    ThrowInputError("command line", "--k", std::to_string(options.k), "must be in [1, 100]");
  }
  if (options.threads < 1) {
    ThrowInputError("command line", "--threads", std::to_string(options.threads), "must be >= 1");
  }
  if (options.gallery < 0) {
    ThrowInputError("command line", "--gallery", std::to_string(options.gallery), "must be >= 0");
  }
  if (predictions.size() != sources.size()) {
    throw std::invalid_argument("Evaluate: predictions and sources differ in length");
  }

  std::vector<DatasetIndex> datasets;
  for (const std::string& dir : options.data_dirs) datasets.push_back(IndexDataset(dir));

  // Match and check every file; group files into methods.
  struct MethodFiles {
    std::string name;
    int k = 0, candidates = 0;
    std::vector<int> file_of_dataset;  ///< -1: none
  };
  std::vector<MethodFiles> file_methods;
  std::vector<std::map<uint64_t, const EpisodePrediction*>> lookup(predictions.size());
  for (size_t f = 0; f < predictions.size(); ++f) {
    const PredictionFile& file = predictions[f];
    const int d = MatchDataset(file, sources[f], datasets);
    CheckFile(file, sources[f], datasets[d], options.k);
    for (const EpisodePrediction& e : file.episodes) lookup[f][e.episode] = &e;
    auto it = std::find_if(file_methods.begin(), file_methods.end(),
                           [&file](const MethodFiles& m) { return m.name == file.method; });
    if (it == file_methods.end()) {
      MethodFiles m;
      m.name = file.method;
      m.k = file.k;
      m.candidates = file.candidates;
      m.file_of_dataset.assign(datasets.size(), -1);
      file_methods.push_back(m);
      it = file_methods.end() - 1;
    }
    if (file.method == "Production" || file.method == "Oracle") {
      ThrowInputError(sources[f], "method", file.method,
                      "is the name of a built-in row; rename it");
    }
    if (it->file_of_dataset[d] >= 0) {
      ThrowInputError(sources[f], "method", file.method,
                      "a second file of this method for " + datasets[d].dir +
                          " (first: " + sources[it->file_of_dataset[d]] + ")");
    }
    it->file_of_dataset[d] = static_cast<int>(f);
    it->candidates = std::max(it->candidates, file.candidates);
  }

  validator::Evaluation out;
  out.blade = LoadBladeSpec(sim::StowsimRoot() + "/assets/blade.urdf");
  for (const DatasetIndex& d : datasets) out.datasets.push_back(d.dir);

  // Missing episodes: refused, or noted and scored as failures.
  for (const MethodFiles& m : file_methods) {
    for (size_t d = 0; d < datasets.size(); ++d) {
      std::vector<uint64_t> missing;
      const int f = m.file_of_dataset[d];
      for (const auto& [index, summary] : datasets[d].episodes) {
        if (f < 0 || lookup[f].count(index) == 0) missing.push_back(index);
      }
      if (missing.empty()) continue;
      std::ostringstream list;
      for (size_t i = 0; i < missing.size() && i < 20; ++i) list << (i ? ", " : "") << missing[i];
      if (missing.size() > 20) list << ", ...";
      if (!options.allow_missing) {
        const std::string what = f >= 0 ? "episodes" : "dataset " + datasets[d].dir;
        ThrowInputError(f >= 0 ? sources[f] : "method " + m.name, what,
                        std::to_string(missing.size()) + " of " +
                            std::to_string(datasets[d].episodes.size()) + " episodes missing (" +
                            list.str() + ")",
                        "every episode of " + datasets[d].dir +
                            " needs a prediction; --allow-missing scores missing ones as failures");
      }
      out.notes.push_back(m.name + ": " + std::to_string(missing.size()) + " of " +
                          std::to_string(datasets[d].episodes.size()) + " episodes of " +
                          datasets[d].dir + " have no prediction and are scored as failures (" +
                          list.str() + ")");
    }
  }

  // Rows: built-in first, then the files' methods in order of appearance.
  if (options.production) {
    validator::EvaluatedMethod m;
    m.name = "Production";
    m.k = 1;
    m.candidates = 1;
    m.source = "built in: the episode's executed critical pose";
    out.methods.push_back(m);
  }
  if (options.oracle) {
    validator::EvaluatedMethod m;
    m.name = "Oracle";
    m.k = options.k;
    m.candidates = options.oracle_candidates;
    m.source =
        "built in: the true affordance set of the episode's strategy (lowest cost first; "
        "candidates round-robin over modes)";
    out.methods.push_back(m);
  }
  const int num_builtin = static_cast<int>(out.methods.size());
  for (const MethodFiles& f : file_methods) {
    validator::EvaluatedMethod m;
    m.name = f.name;
    m.k = f.k;
    m.candidates = f.candidates;
    for (int i : f.file_of_dataset) {
      if (i < 0) continue;
      m.source += (m.source.empty() ? "" : ", ") + sources[i];
    }
    out.methods.push_back(m);
  }
  const int num_methods = static_cast<int>(out.methods.size());
  // Gallery blades come from the first file's method, else Oracle, else Production.
  const int gallery_method = num_methods > num_builtin ? num_builtin : num_methods - 1;

  // Scenes in dataset order, then episode order.
  std::vector<EpisodeKey> gallery_keys;
  {
    std::vector<EpisodeKey> main, all;
    for (size_t d = 0; d < datasets.size(); ++d) {
      for (const auto& [index, summary] : datasets[d].episodes) {
        all.push_back({static_cast<int>(d), index});
        if (datasets[d].family != kShiftFamily) main.push_back(all.back());
      }
    }
    const std::vector<EpisodeKey>& from = main.empty() ? all : main;
    const int g = std::min<int>(options.gallery, static_cast<int>(from.size()));
    for (int i = 0; i < g && gallery_method >= 0; ++i) {
      gallery_keys.push_back(from[(2 * i + 1) * from.size() / (2 * g)]);
    }
  }

  const BladeSpec& blade = out.blade;
  std::vector<std::optional<bool>>
      production_failed;  ///< per scene, from the stored replay outcome
  for (size_t d = 0; d < datasets.size(); ++d) {
    const DatasetIndex& ds = datasets[d];
    if (options.progress)
      std::fprintf(stderr, "evaluate: %s (%zu episodes)\n", ds.dir.c_str(), ds.episodes.size());
    for (const std::string& shard : ds.shards) {
      std::vector<Episode> episodes = ReadShard(shard);
      for (const Episode& ep : episodes) {
        if (!ep.perception) {
          ThrowInputError(shard, EpisodeField(ep.index, "perception"), "(missing)",
                          "the paper's protocol scores against the reconstruction; run `stowsim "
                          "voxelize --data " +
                              ds.dir + "` first");
        }
      }
      std::vector<EpisodeResult> results(episodes.size());
      std::atomic<size_t> next{0};
      std::exception_ptr error;
      std::mutex error_mutex;
      const auto work = [&]() {
        for (size_t i = next++; i < episodes.size(); i = next++) {
          try {
            const Episode& ep = episodes[i];
            const EpisodeKey key{static_cast<int>(d), ep.index};
            const std::array<validator::CostField, kNumCostAgainst> fields = {
                validator::CostField(CostGeometryFromPerception(*ep.perception, ep.scene.pod)),
                validator::CostField(validator::CostGeometryFromScene(ep.scene))};
            EpisodeResult& r = results[i];
            r.methods.resize(num_methods);
            for (int m = 0; m < num_methods; ++m) {
              const std::string& name = out.methods[m].name;
              MethodPlacements p;
              if (m < num_builtin) {
                p = name == "Production" ? Production(ep)
                                         : Oracle(ep, options.k, options.oracle_candidates);
              } else {
                const int f = file_methods[m - num_builtin].file_of_dataset[d];
                const EpisodePrediction* pred = nullptr;
                if (f >= 0) {
                  const auto it = lookup[f].find(ep.index);
                  if (it != lookup[f].end()) pred = it->second;
                }
                p = FromPrediction(pred);
              }
              std::optional<bool> replay_top1, replay_best;
              if (m < num_builtin && name == "Production" && ep.replay) {
                replay_top1 = replay_best = ep.replay->success();  // K = 1: best-of-5 is the top-1
              }
              if (const auto mr = options.replay.find(name); mr != options.replay.end()) {
                if (const auto er = mr->second.find(key); er != mr->second.end()) {
                  replay_top1 = er->second.top1;
                  replay_best = er->second.best_of_5;
                }
              }
              // Physics replay of the top placements (up to 5), each expanded
              // into the episode's strategy trajectory; Production keeps its
              // stored outcome.
              std::vector<std::optional<bool>> replayed;
              if (options.replay_config && name != "Production" && !p.missing &&
                  !replay_top1) {
                const std::string context = "episode " + std::to_string(ep.index);
                for (size_t b = 0; b < std::min<size_t>(5, p.top_k.size()); ++b) {
                  const std::vector<validator::ReplayStep> steps = validator::ExpandTrajectory(
                      ep.strategy, p.top_k[b], ep.scene.pod, blade, context);
                  replayed.push_back(
                      validator::Replay(ep.scene, blade, steps, *options.replay_config, context)
                          .success());
                }
                if (!replayed.empty()) {
                  replay_top1 = *replayed[0];
                  replay_best = false;
                  for (const auto& v : replayed) replay_best = *replay_best || *v;
                }
              }
              for (int g = 0; g < kNumCostAgainst; ++g) {
                validator::SceneInput in;
                in.strategy = ep.strategy;
                in.missing = p.missing;
                in.replay_top1 = replay_top1;
                in.replay_best_of_5 = replay_best;
                for (const BladePlacement& q : p.top_k) {
                  in.top_k.push_back(Score(fields[g], blade, q, ep.strategy));
                }
                for (const BladePlacement& q : p.candidates) {
                  in.candidate_tips_B.push_back(q.TipInB());
                  in.candidate_valid.push_back(Score(fields[g], blade, q, ep.strategy).cost <
                                               validator::kValidCost);
                }
                r.methods[m][g] = validator::ComputeSceneMetrics(in);
                if (m == gallery_method && std::find(gallery_keys.begin(), gallery_keys.end(),
                                                     key) != gallery_keys.end()) {
                  r.gallery_blades.resize(std::min<size_t>(5, p.top_k.size()));
                  for (size_t b = 0; b < r.gallery_blades.size(); ++b) {
                    r.gallery_blades[b].placement = p.top_k[b];
                    r.gallery_blades[b].cost[g] = in.top_k[b].cost;
                    r.gallery_blades[b].replay_success =
                        b < replayed.size() ? replayed[b]
                                            : (b == 0 ? replay_top1 : std::optional<bool>());
                  }
                }
              }
            }
          } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = episodes.size();
          }
        }
      };
      const int n_threads =
          std::max(1, std::min<int>(options.threads, static_cast<int>(episodes.size())));
      std::vector<std::thread> pool;
      for (int t = 1; t < n_threads; ++t) pool.emplace_back(work);
      work();
      for (std::thread& t : pool) t.join();
      if (error) std::rethrow_exception(error);

      for (size_t i = 0; i < episodes.size(); ++i) {
        const Episode& ep = episodes[i];
        validator::EvaluatedScene s;
        s.dataset = static_cast<int>(d);
        s.episode = ep.index;
        s.family = ds.family;
        s.strategy = ep.strategy;
        s.gcu = ep.scene.gcu;
        out.scenes.push_back(s);
        production_failed.push_back(ep.replay ? std::optional<bool>(!ep.replay->success())
                                              : std::nullopt);
        for (int m = 0; m < num_methods; ++m) {
          for (int g = 0; g < kNumCostAgainst; ++g) {
            out.methods[m].scenes[g].push_back(results[i].methods[m][g]);
          }
        }
        const EpisodeKey key{static_cast<int>(d), ep.index};
        if (std::find(gallery_keys.begin(), gallery_keys.end(), key) != gallery_keys.end()) {
          validator::GalleryScene gs;
          gs.title = ds.dir + " episode " + std::to_string(ep.index);
          gs.strategy = ep.strategy;
          gs.gcu = ep.scene.gcu;
          gs.rgb = ep.rgb.clone();
          gs.intrinsics = ep.scene.intrinsics;
          gs.X_BC = ep.scene.X_BC;
          for (const TriangleMesh& w : ep.perception->walls) gs.reconstruction.push_back(w);
          for (const TriangleMesh& o : ep.perception->objects) gs.reconstruction.push_back(o);
          gs.method = out.methods[gallery_method].name;
          gs.blades = results[i].gallery_blades;
          out.gallery.push_back(std::move(gs));
        }
      }
    }
  }

  // Splits.
  const int n = static_cast<int>(out.scenes.size());
  validator::Split main{
      "main", "every episode of the datasets whose family is not test_shift", {}, ""};
  validator::Split clutter{"high_clutter", "main-split episodes with GCU > 0.5", {}, ""};
  validator::Split shifted{
      "shifted", "every episode of the datasets whose family is test_shift", {}, ""};
  validator::Split hard{
      "challenging", "episodes whose production trajectory failed in physics replay", {}, ""};
  int replayed = 0;  // scenes with a stored production replay outcome
  for (int i = 0; i < n; ++i) {
    const validator::EvaluatedScene& s = out.scenes[i];
    if (s.family == kShiftFamily) {
      shifted.scenes.push_back(i);
    } else {
      main.scenes.push_back(i);
      if (s.gcu > kHighClutterGcu) clutter.scenes.push_back(i);
    }
    const bool failed = options.challenging ? options.challenging->count({s.dataset, s.episode}) > 0
                                            : production_failed[i].value_or(false);
    if (failed) hard.scenes.push_back(i);
    if (production_failed[i]) ++replayed;
  }
  if (main.scenes.empty()) main.note = "no dataset of a main-test family was given";
  if (clutter.scenes.empty()) clutter.note = "no main-split episode has GCU > 0.5";
  if (shifted.scenes.empty()) shifted.note = "no --data dataset has family test_shift";
  if (options.challenging) {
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
  out.splits = {main, clutter, shifted, hard};
  return out;
}

}  // namespace stowsim::generator
