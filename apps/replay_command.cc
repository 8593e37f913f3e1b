// `stowsim replay`: physics replay of a dataset's production trajectories or of
// a prediction file's top-1 placements, per-episode verdicts, a summary and
// the static-cost vs replay agreement report (validator/agreement.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "apps/commands.h"
#include "apps/output_path.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/share_dir.h"
#include "generator/affordances.h"
#include "generator/episode_builder.h"
#include "generator/replay_frames.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "sim/scene_config.h"
#include "validator/agreement.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"

namespace stowsim::apps {
namespace {

namespace fs = std::filesystem;
using io::Episode;

constexpr uint64_t kOracleStream = 0x6f7261636c65ULL;  // "oracle": --oracle random

struct ReplayOptionsCli {
  std::string data, pred, oracle, frames, config, out;
  int64_t episode = -1;
  int threads = 1;
};

/// One replay to run: what to replay and what the static metric says of it.
struct Task {
  const Episode* episode = nullptr;
  std::vector<validator::TrajectoryStep> steps;  ///< empty: expand `critical` when replaying
  BladePlacement critical;
  validator::ReplayResult result;
  double static_cost = 0;
};

std::string CsvField(std::string s) {
  for (char& c : s)
    if (c == '"') c = '\'';
  return "\"" + s + "\"";
}

/// --pred's predictions by episode index; none without --pred.
std::map<uint64_t, io::EpisodePrediction> ReadPredictionsByEpisode(const std::string& pred) {
  std::map<uint64_t, io::EpisodePrediction> predictions;
  if (!pred.empty()) {
    io::PredictionFile file = io::ReadPredictions(pred);
    for (io::EpisodePrediction& p : file.episodes) predictions[p.episode] = std::move(p);
  }
  return predictions;
}

/// A prediction for an episode the dataset does not have is a file made for
/// another dataset: refused before any replay, as `evaluate` does.
void CheckPredictedEpisodesExist(const ReplayOptionsCli& o,
                                 const std::map<uint64_t, io::EpisodePrediction>& predictions,
                                 const io::DatasetIndex& dataset) {
  if (predictions.empty()) return;
  std::set<uint64_t> indices;
  for (const io::DatasetIndex::Entry& e : dataset.entries) indices.insert(e.episode);
  for (const auto& [index, p] : predictions) {
    if (indices.count(index) == 0) {
      ThrowInputError(o.pred, "episode " + std::to_string(index), "(unknown)",
                      "dataset " + o.data + " has no such episode (it has " +
                          std::to_string(indices.size()) + " episodes)");
    }
  }
}

bool ShardHolds(const io::DatasetIndex::Shard& shard, uint64_t episode) {
  bool here = false;
  for (const io::EpisodeSummary& s : shard.episodes) here = here || s.index == episode;
  return here;
}

/// What to replay of `ep`: a line of its true affordance set (--oracle), its
/// production trajectory, or the top-1 of its prediction (--pred). Nothing,
/// after a line saying so, for an --oracle episode without a true line.
std::optional<Task> TaskFor(const Episode& ep, const ReplayOptionsCli& o,
                            const std::map<uint64_t, io::EpisodePrediction>& predictions) {
  const std::string context = "episode " + std::to_string(ep.index);
  Task task;
  task.episode = &ep;
  if (!o.oracle.empty()) {
    const std::vector<int> lines = generator::LinesByCost(ep.affordances, ep.strategy);
    if (lines.empty()) {
      std::printf("%8llu  %-6s  %7s  skipped: no true %s line in the affordance set\n",
                  static_cast<unsigned long long>(ep.index), Name(ep.strategy), "-",
                  Name(ep.strategy));
      return std::nullopt;
    }
    Rng rng(Rng::DeriveSeed(ep.seed, kOracleStream));
    const size_t pick =
        o.oracle == "best"
            ? 0
            : static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(lines.size()) - 1));
    task.critical = generator::PlacementOf(ep.affordances[lines[pick]]);
  } else if (o.pred.empty()) {
    task.steps = ep.trajectory;
    task.critical = ep.critical().placement;
  } else {
    const auto it = predictions.find(ep.index);
    if (it == predictions.end() || it->second.top_k.empty()) {
      ThrowInputError(o.pred, context, "(missing)",
                      "the prediction file has no top-1 placement for this episode");
    }
    if (!it->second.content_hash.empty() && it->second.content_hash != ep.content_hash) {
      ThrowInputError(o.pred, context + ".content_hash", it->second.content_hash,
                      "must match the dataset's episode (" + ep.content_hash + ")");
    }
    task.critical = it->second.top_k.front().placement;
  }
  return task;
}

/// The tasks of one shard's episodes (only --episode's, when given; then
/// `*found_episode` becomes true if it is here).
std::vector<Task> TasksOf(const std::vector<Episode>& episodes, const ReplayOptionsCli& o,
                          const std::map<uint64_t, io::EpisodePrediction>& predictions,
                          bool* found_episode) {
  std::vector<Task> tasks;
  for (const Episode& ep : episodes) {
    if (o.episode >= 0 && ep.index != static_cast<uint64_t>(o.episode)) continue;
    *found_episode = true;
    std::optional<Task> task = TaskFor(ep, o, predictions);
    if (task) tasks.push_back(std::move(*task));
  }
  return tasks;
}

/// Replays in parallel; results land in their task, so output order and
/// values do not depend on --threads. With --frames, the frames of the one
/// task go to `frames`.
void ReplayTasks(const ReplayOptionsCli& o, const BladeSpec& blade,
                 const validator::ReplayConfig& config, std::vector<Task>* tasks,
                 std::vector<validator::ReplayFrame>* frames) {
  ParallelFor(tasks->size(), o.threads, [&](size_t k, int) {
    Task& t = (*tasks)[k];
    const Episode& ep = *t.episode;
    const validator::CostField field(validator::CostGeometryFromScene(ep.scene));
    t.static_cost = validator::EvaluateCost(field, blade, t.critical, ep.strategy).total;
    const std::string context = "episode " + std::to_string(ep.index);
    if (t.steps.empty()) {
      t.steps =
          validator::ExpandTrajectory(ep.strategy, t.critical, field, ep.scene.pod, blade, context);
    }
    validator::ReplayOptions options;
    if (!o.frames.empty()) {
      options.on_frame = [&](const validator::ReplayFrame& f) { frames->push_back(f); };
    }
    t.result = validator::Replay(ep.scene, blade, t.steps, config, context, options);
  });
}

constexpr const char* kCsvHeader =
    "episode,strategy,static_cost,static_valid,verdict,detail,reached_extension,"
    "achieved_extension,commanded_extension,max_blade_force,max_back_deflection,"
    "max_side_deflection,items_ejected,items_toppled,max_item_displacement,steps\n";

/// The task's line of the --out CSV (columns: kCsvHeader).
std::string CsvRow(const Task& t) {
  const Episode& ep = *t.episode;
  const validator::ReplayResult& r = t.result;
  const double side =
      std::max({r.max_wall_deflection[0], r.max_wall_deflection[1], r.max_wall_deflection[2]});
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%llu,%s,%.4f,%d,%s,%s,%d,%.4f,%.4f,%.3f,%.4f,%.4f,%d,%d,%.4f,%d\n",
                static_cast<unsigned long long>(ep.index), Name(ep.strategy), t.static_cost,
                t.static_cost < 1.0 ? 1 : 0, Name(r.verdict), CsvField(r.detail).c_str(),
                r.reached_extension ? 1 : 0, r.achieved_extension, r.commanded_extension,
                r.max_blade_force, r.max_wall_deflection[static_cast<int>(WallFace::kBack)], side,
                r.items_ejected, r.items_toppled, r.max_item_displacement, r.steps);
  return buf;
}

/// Prints the agreement report and, with --out, writes the CSV and the report
/// next to it.
void ReportAgreement(const ReplayOptionsCli& o, const std::vector<validator::AgreementRow>& rows,
                     const std::string& csv) {
  const validator::AgreementReport report = validator::ComputeAgreement(rows);
  const std::string what = !o.oracle.empty() ? "the " + o.oracle + " true line per episode"
                           : o.pred.empty()  ? "production trajectories"
                                             : "top-1 of " + o.pred;
  std::printf("\n%s: %s\n%s", o.data.c_str(), what.c_str(),
              validator::FormatAgreement(report).c_str());
  if (o.out.empty()) return;
  WriteTextAtomically(o.out, csv);
  const fs::path stem = fs::path(o.out).replace_extension();
  WriteTextAtomically(stem.string() + ".agreement.csv", validator::AgreementCsv(report));
  WriteTextAtomically(stem.string() + ".agreement.json", validator::AgreementJson(report));
  std::printf("wrote %s, %s.agreement.csv and %s.agreement.json\n", o.out.c_str(),
              stem.string().c_str(), stem.string().c_str());
}

int RunReplay(const ReplayOptionsCli& o) {
  const validator::ReplayConfig config = validator::LoadReplayConfig(o.config);
  const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
  if (!o.frames.empty() && o.episode < 0) {
    ThrowInputError("command line", "--frames", o.frames, "needs --episode ID");
  }
  const std::map<uint64_t, io::EpisodePrediction> predictions = ReadPredictionsByEpisode(o.pred);
  const io::DatasetIndex dataset = io::OpenDatasets({o.data});
  CheckPredictedEpisodesExist(o, predictions, dataset);
  // After the input checks, so a refused run makes no directory; before any replay.
  if (!o.out.empty()) CreateOutputDirectory(o.out, "--out");

  std::vector<validator::AgreementRow> rows;
  std::string csv = kCsvHeader;
  bool found_episode = false;
  std::printf("%8s  %-6s  %7s  %s\n", "episode", "strat", "C_total", "replay");
  for (const io::DatasetIndex::Shard& shard : dataset.shards) {
    if (o.episode >= 0 && !ShardHolds(shard, static_cast<uint64_t>(o.episode))) continue;
    const std::vector<Episode> episodes = io::ReadShard(shard.path);
    std::vector<Task> tasks = TasksOf(episodes, o, predictions, &found_episode);
    std::vector<validator::ReplayFrame> frames;  // only with --episode: one task
    ReplayTasks(o, blade, config, &tasks, &frames);
    for (const Task& t : tasks) {
      const Episode& ep = *t.episode;
      const validator::ReplayResult& r = t.result;
      std::printf("%8llu  %-6s  %7.2f  %s\n", static_cast<unsigned long long>(ep.index),
                  Name(ep.strategy), t.static_cost, validator::FormatReplayResult(r).c_str());
      rows.push_back({ep.index, ep.strategy, t.static_cost, r.verdict, r.detail});
      csv += CsvRow(t);
      if (!o.frames.empty()) generator::RenderReplayFrames(ep, blade, frames, o.frames);
    }
  }
  if (o.episode >= 0 && !found_episode) {
    ThrowInputError(o.data, "--episode", std::to_string(o.episode),
                    "no such episode in the dataset's complete shards");
  }
  ReportAgreement(o, rows, csv);
  if (!o.frames.empty()) std::printf("frames and replay.avi in %s\n", o.frames.c_str());
  return 0;
}

}  // namespace

Command AddReplayCommand(CLI::App& root) {
  auto o = std::make_shared<ReplayOptionsCli>();
  o->config = StowsimRoot() + "/config/replay.yaml";
  CLI::App* cmd = root.add_subcommand(
      "replay",
      "Replay blade insertions in physics (docs/replay.md): each episode's stored production\n"
      "trajectory, or with --pred each episode's top-1 prediction expanded into the episode's\n"
      "production strategy, or with --oracle a line of the true affordance set. Prints\n"
      "per-episode verdicts, the success rate, failure reasons and the static-validity\n"
      "(C_total < 1) vs replay-success confusion matrix, overall and per strategy.");
  cmd->add_option("--data", o->data, "dataset directory")->required();
  CLI::Option* pred = cmd->add_option("--pred", o->pred, "prediction file (docs/predictions.md)");
  cmd->add_option("--oracle", o->oracle,
                  "replay a line of the true affordance set instead, expanded into the episode's\n"
                  "strategy: best = the lowest-cost line (the Oracle's top-1), random = a seeded\n"
                  "random line (seed from the episode's)")
      ->check(CLI::IsMember({"best", "random"}))
      ->excludes(pred);
  cmd->add_option("--episode", o->episode, "replay only this episode (dataset index)");
  cmd->add_option("--frames", o->frames,
                  "with --episode: render the replay as PNG frames and replay.avi into this dir");
  cmd->add_option("--config", o->config, "replay thresholds (YAML)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "worker threads (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "per-episode CSV; the agreement report goes next to it as "
                  "<stem>.agreement.csv and .json (its directory is created if missing)");
  return {cmd, [o] { return RunReplay(*o); }};
}

}  // namespace stowsim::apps
