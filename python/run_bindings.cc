// stowsim._core: replay, generate, scene, episode_seed and evaluate (docs/python.md).
#include <pybind11/stl.h>

#include <thread>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/share_dir.h"
#include "eval/evaluate.h"
#include "eval/report.h"
#include "generator/episode_builder.h"
#include "generator/generate.h"
#include "generator/replay_frames.h"
#include "io/predictions.h"
#include "python/common.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"
#include "validator/replay.h"
#include "validator/trajectory.h"

namespace stowsim::python {
namespace {

int Workers(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

std::string ReplayConfigPath(const py::object& config) {
  return config.is_none() ? StowsimRoot() + "/config/replay.yaml"
                          : static_cast<std::string>(py::str(config));
}

py::object ReplayCall(const std::shared_ptr<PyEpisode>& e, const py::object& pose,
                      const py::object& extension, const py::object& strategy_name,
                      const py::object& frames_dir_arg, const py::object& config_arg, int threads) {
  const validator::ReplayConfig config = validator::LoadReplayConfig(ReplayConfigPath(config_arg));
  const std::string frames_dir =
      frames_dir_arg.is_none() ? "" : static_cast<std::string>(py::str(frames_dir_arg));
  const io::Episode& ep = e->ep();
  const std::string context = "episode " + std::to_string(ep.index);
  // What to replay: the stored production trajectory (pose None), or each
  // placement expanded into the strategy's trajectory against the true meshes.
  const bool production = pose.is_none();
  bool single = true;
  std::vector<BladePlacement> placements;
  validator::Strategy strategy = ep.strategy;
  std::shared_ptr<validator::CostField> field;
  if (production) {
    if (!strategy_name.is_none()) {
      ThrowInputError("stowsim.replay", "strategy", py::str(strategy_name),
                      "applies to a pose; the production trajectory (pose=None) has its own");
    }
  } else {
    if (extension.is_none()) {
      ThrowInputError("stowsim.replay", "extension", "None", "a pose needs its extension (m)");
    }
    placements =
        Placements(pose.cast<F64Array>(), extension.cast<F64Array>(), "stowsim.replay", &single);
    strategy = StrategyArg(strategy_name, ep.strategy, "stowsim.replay");
    field = e->Field(eval::CostAgainst::kTrue);
  }
  const size_t n = production ? 1 : placements.size();
  if (!single && !frames_dir.empty()) {
    ThrowInputError("stowsim.replay", "frames_dir", frames_dir,
                    "renders one replay: give one pose, not " + std::to_string(n));
  }
  std::vector<validator::ReplayResult> results(n);
  {
    py::gil_scoped_release release;
    std::vector<validator::ReplayFrame> frames;
    ParallelFor(n, Workers(threads), [&](size_t i, int) {
      const std::string where = single ? context : context + " pose[" + std::to_string(i) + "]";
      const std::vector<validator::TrajectoryStep> steps =
          production ? ep.trajectory
                     : validator::ExpandTrajectory(strategy, placements[i], *field, ep.scene.pod,
                                                   ShippedBlade(), where);
      validator::ReplayOptions options;
      if (!frames_dir.empty()) {
        options.on_frame = [&frames](const validator::ReplayFrame& f) { frames.push_back(f); };
      }
      results[i] = validator::Replay(ep.scene, ShippedBlade(), steps, config, where, options);
    });
    if (!frames_dir.empty()) generator::RenderReplayFrames(ep, ShippedBlade(), frames, frames_dir);
  }
  if (single) return ReplayDict(results[0]);
  py::list out;
  for (const validator::ReplayResult& r : results) out.append(ReplayDict(r));
  return std::move(out);
}

py::dict SummaryDict(const generator::DatasetSummary& s) {
  py::dict d;
  d["episodes"] = s.episodes;
  d["shards"] = s.shards;
  d["data_versions"] = s.data_versions;
  d["generated"] = s.generated;
  d["strategies"] = s.strategies;
  d["gcu_histogram"] = s.gcu_histogram;
  d["mean_production_cost"] = s.mean_production_cost;
  d["production_valid"] = s.production_valid;
  d["mean_modes"] = s.mean_modes;
  d["mean_affordances"] = s.mean_affordances;
  d["mean_items"] = s.mean_items;
  d["replayed"] = s.replayed;
  d["replay_failures"] = s.replay_failures;
  d["rejections"] = s.rejections;
  d["rejection_reasons"] = s.rejection_reasons;
  d["seconds"] = s.seconds;
  return d;
}

}  // namespace

py::dict ReplayDict(const validator::ReplayResult& r) {
  py::dict d;
  d["success"] = r.success();
  d["verdict"] = Name(r.verdict);
  d["detail"] = r.detail;
  d["failed_step"] = r.failed_step;
  d["failure_time"] = r.failure_time;
  d["commanded_extension"] = r.commanded_extension;
  d["achieved_extension"] = r.achieved_extension;
  d["reached_extension"] = r.reached_extension;
  d["max_blade_force"] = r.max_blade_force;
  d["max_wall_deflection"] =
      std::vector<double>(r.max_wall_deflection.begin(), r.max_wall_deflection.end());
  d["back_push_through"] = r.back_push_through;
  d["lateral_push_through"] = r.lateral_push_through;
  d["items_ejected"] = r.items_ejected;
  d["items_toppled"] = r.items_toppled;
  d["max_item_displacement"] = r.max_item_displacement;
  d["max_item_tilt"] = r.max_item_tilt;
  d["steps"] = r.steps;
  py::list items;
  for (const validator::ItemReplay& it : r.items) {
    py::dict i;
    i["max_blade_force"] = it.max_blade_force;
    i["displacement"] = it.displacement;
    i["tilt"] = it.tilt;
    i["ejected"] = it.ejected;
    i["toppled"] = it.toppled;
    items.append(i);
  }
  d["items"] = items;
  return d;
}

void BindRuns(py::module_& m) {
  m.def("replay", &ReplayCall, py::arg("episode"), py::arg("pose") = py::none(),
        py::arg("extension") = py::none(), py::arg("strategy") = py::none(),
        py::arg("frames_dir") = py::none(), py::arg("config") = py::none(), py::arg("threads") = 0,
        "Physics replay (docs/replay.md). pose None: the episode's stored production "
        "trajectory; else one pose (7 numbers) or N x 7 with extension(s), each expanded into "
        "`strategy`'s trajectory (None: the episode's) and replayed: a dict, or a list of N. "
        "frames_dir (one replay): PNG frames and replay.avi. config: replay YAML "
        "(None: config/replay.yaml).");

  m.def(
      "episode_seed",
      [](uint64_t base_seed, uint64_t index) { return generator::EpisodeSeed(base_seed, index); },
      py::arg("base_seed"), py::arg("index"),
      "The scene seed of episode `index` of a dataset generated with --seed base_seed.");

  m.def(
      "scene",
      [](const std::string& config_path, uint64_t seed, uint64_t index, bool perceive,
         bool replay) {
        const sim::SceneConfig config = sim::LoadSceneConfig(config_path);
        const generator::EpisodeRecipe recipe = generator::RecipeFor(config, perceive, replay);
        auto out = std::make_shared<PyEpisode>();
        {
          py::gil_scoped_release release;
          sim::SetRenderThreads(1);
          sim::Renderer renderer(config.intrinsics.width, config.intrinsics.height);
          out->episode = std::make_shared<const io::Episode>(
              generator::BuildEpisode(recipe, index, seed, &renderer));
        }
        out->dataset = config_path + " seed " + std::to_string(seed);
        return out;
      },
      py::arg("config"), py::arg("seed"), py::arg("index") = 0, py::arg("perceive") = true,
      py::arg("replay") = true,
      "One episode built in memory, as `stowsim generate` builds episode `index` from scene seed "
      "`seed` (episode_seed(base, index) for a dataset's): settled scene, view, production "
      "policy, affordance set, perception and production replay.");

  m.def(
      "generate",
      [](const std::string& config, uint64_t episodes, const std::string& out, uint64_t seed,
         int threads, bool perceive, bool replay, int episodes_per_shard, py::object shard,
         bool progress) {
        generator::GenerateOptions o;
        o.config_path = config;
        o.episodes = episodes;
        o.out_dir = out;
        o.seed = seed;
        o.threads = threads;
        o.perceive = perceive;
        o.replay = replay;
        o.episodes_per_shard = episodes_per_shard;
        o.progress = progress;
        if (!shard.is_none()) {
          const auto [i, n] = shard.cast<std::pair<int, int>>();
          o.only_shard = i;
          o.shard_count = n;
        }
        py::gil_scoped_release release;
        sim::SetRenderThreads(1);
        return generator::RunGenerate(o);
      },
      py::arg("config"), py::arg("episodes"), py::arg("out"), py::arg("seed") = 0,
      py::arg("threads") = 1, py::arg("perceive") = true, py::arg("replay") = true,
      py::arg("episodes_per_shard") = 50, py::arg("shard") = py::none(),
      py::arg("progress") = false,
      "`stowsim generate`: episodes into sharded HDF5 under `out` (resumable; the same "
      "bytes for every `threads`). shard=(i, n): only shard i of n. Returns the summary.");
  py::class_<generator::DatasetSummary>(m, "DatasetSummary")
      .def("as_dict", &SummaryDict)
      .def("__getitem__", [](const generator::DatasetSummary& s,
                             const std::string& key) { return SummaryDict(s)[key.c_str()]; })
      .def("__repr__",
           [](const generator::DatasetSummary& s) { return generator::FormatSummary(s); });

  m.def(
      "evaluate",
      [](const std::vector<std::string>& data_dirs, const std::vector<std::string>& pred_files,
         const std::string& out_dir, bool replay, int threads, int k, bool allow_missing,
         const py::object& replay_config, bool progress, bool allow_mixed_versions, int bootstrap,
         uint64_t bootstrap_seed) {
        eval::EvaluateOptions o;
        o.bootstrap = bootstrap;
        o.bootstrap_seed = bootstrap_seed;
        o.data_dirs = data_dirs;
        o.threads = Workers(threads);
        o.k = k;
        o.allow_missing = allow_missing;
        o.allow_mixed_versions = allow_mixed_versions;
        o.progress = progress;
        if (replay) o.replay_config = validator::LoadReplayConfig(ReplayConfigPath(replay_config));
        eval::ReportFiles files;
        {
          py::gil_scoped_release release;
          std::vector<std::string> paths;
          const std::vector<io::PredictionFile> predictions =
              eval::ReadLabelledPredictions(pred_files, &paths);
          const eval::Evaluation evaluation = eval::Evaluate(o, predictions, paths);
          files = eval::WriteReport(evaluation, out_dir);
        }
        py::dict d;
        const py::object text =
            py::module_::import("pathlib").attr("Path")(files.metrics_json).attr("read_text")();
        d["metrics"] = py::module_::import("json").attr("loads")(text);
        d["index_html"] = files.index_html;
        d["tables_md"] = files.tables_md;
        d["metrics_json"] = files.metrics_json;
        return d;
      },
      py::arg("data_dirs"), py::arg("pred_files"), py::arg("out_dir"), py::arg("replay") = true,
      py::arg("threads") = 0, py::arg("k") = 5, py::arg("allow_missing") = false,
      py::arg("replay_config") = py::none(), py::arg("progress") = false,
      py::arg("allow_mixed_versions") = false, py::arg("bootstrap") = 1000,
      py::arg("bootstrap_seed") = 0,
      "`stowsim evaluate`: the paper's tables for prediction files on test datasets, the report "
      "written to out_dir. pred_files: paths, or 'LABEL=PATH' to name a file's row LABEL (two "
      "models of one method in one report). bootstrap: resamples of the 95 % intervals over "
      "scenes (0: none), drawn from bootstrap_seed. Returns {'metrics': metrics.json as a dict, "
      "'index_html', "
      "'tables_md', 'metrics_json'}.");
}

}  // namespace stowsim::python
