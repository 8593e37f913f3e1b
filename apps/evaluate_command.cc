// `stowsim evaluate`: the paper's evaluation protocol on test datasets, for
// prediction files and the built-in Production and Oracle rows; writes the
// report (eval/report.h) and prints the main table.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "core/errors.h"
#include "core/share_dir.h"
#include "eval/evaluate.h"
#include "eval/report.h"
#include "io/predictions.h"
#include "sim/scene_config.h"
#include "validator/replay.h"

namespace stowsim::apps {

Command AddEvaluateCommand(CLI::App& root) {
  struct Options {
    eval::EvaluateOptions evaluate;
    std::vector<std::string> predictions;
    std::string out = "report";
    std::string replay_config = StowsimRoot() + "/config/replay.yaml";
    bool no_replay = false;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "evaluate",
      "Score blade predictions with the paper's protocol (docs/metrics.md, docs/evaluating.md).\n"
      "Every method's top-K placements and candidates are costed (C_total, cm) under each\n"
      "episode's strategy against the reconstructed meshes (the paper's protocol) and the true\n"
      "meshes, per strategy and overall, on the splits main, high_clutter (GCU > 0.5), shifted\n"
      "(family test_shift) and challenging (episodes whose stored production replay failed;\n"
      "empty for datasets made with --no-replay). Two rows are built in: Production (the\n"
      "executed critical pose, K = 1, with its stored replay verdict) and Oracle (the true\n"
      "affordance set). A prediction file that misses episodes, names unknown ones, carries\n"
      "another dataset's content hash or a different K is refused. Writes OUT/index.html\n"
      "(self-contained), tables.md, metrics.json, main.csv, multimodal.csv and cov_k.csv;\n"
      "prints the main table against reconstructed and true meshes (the report's tables add\n"
      "95 % bootstrap intervals over scenes, --bootstrap). Each method's top " +
          std::to_string(eval::kReplayTopK) +
          "\nplacements are replayed in physics (top-1 and best-of-" +
          std::to_string(eval::kReplayTopK) + " success) unless --no-replay.");
  cmd->add_option("--data", opt->evaluate.data_dirs,
                  "test dataset directory (repeatable; must be voxelized)")
      ->required();
  cmd->add_option("--pred", opt->predictions,
                  "prediction file (docs/predictions.md; repeatable), or LABEL=FILE to show "
                  "that file's row as LABEL instead of its method name (two models of one "
                  "method side by side). Files are matched to the --data dataset by their "
                  "content hashes; files with the same row name form one row. None: only "
                  "Production and Oracle");
  cmd->add_option("--out", opt->out, "report directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--k", opt->evaluate.k,
                  "the K every prediction file must have (Cov_K is shown up to it)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--threads", opt->evaluate.threads,
                  "worker threads for the cost evaluation (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--gallery", opt->evaluate.gallery,
                  "scenes shown in the report's gallery (spread over the main split)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--bootstrap", opt->evaluate.bootstrap,
                  "resamples of the 95 % bootstrap interval over scenes shown beside every "
                  "C_avg, Viol, Cov_K, σ_tip, N_m, Cov and replay figure (0: none)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--bootstrap-seed", opt->evaluate.bootstrap_seed,
                  "seed of the bootstrap's resamples (the intervals depend on it, not on "
                  "--threads)")
      ->capture_default_str();
  cmd->add_flag(
      "--allow-missing", opt->evaluate.allow_missing,
      "score episodes a prediction file misses as failures (reported) instead of refusing");
  cmd->add_flag("--allow-mixed-versions", opt->evaluate.allow_mixed_versions,
                "score datasets (or shards) of different data versions (docs/dataset.md) "
                "together, with a note, instead of refusing them");
  cmd->add_option("--replay-config", opt->replay_config,
                  "physics replay thresholds (docs/replay.md)")
      ->capture_default_str();
  cmd->add_flag("--no-replay", opt->no_replay,
                "skip the physics replay of each method's top-" +
                    std::to_string(eval::kReplayTopK) +
                    " placements (the replay columns "
                    "then show only Production's stored outcome)");
  cmd->add_flag("--quiet", opt->quiet, "no progress bar on stderr");
  return {
      cmd, [opt] {
        std::vector<std::string> paths;
        const std::vector<io::PredictionFile> files =
            eval::ReadLabelledPredictions(opt->predictions, &paths);
        opt->evaluate.progress = !opt->quiet;
        if (!opt->no_replay) {
          opt->evaluate.replay_config = validator::LoadReplayConfig(opt->replay_config);
        }
        const eval::Evaluation evaluation = eval::Evaluate(opt->evaluate, files, paths);
        const eval::ReportFiles report = eval::WriteReport(evaluation, opt->out);
        std::printf(
            "Main split (%zu scenes), C_total (cm) against reconstructed meshes:\n%s\n",
            evaluation.splits.at(0).scenes.size(),
            eval::FormatMainTableText(evaluation, 0, eval::CostAgainst::kReconstructed).c_str());
        std::printf("Against true meshes:\n%s\n",
                    eval::FormatMainTableText(evaluation, 0, eval::CostAgainst::kTrue).c_str());
        for (const std::string& note : evaluation.notes) std::printf("note: %s\n", note.c_str());
        std::printf("report: %s\n", report.index_html.c_str());
        return 0;
      }};
}

}  // namespace stowsim::apps
