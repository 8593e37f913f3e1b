// `stowsim calibrate`: datasets held against the paper's real production
// statistics (eval/calibration.h); writes calibration.md, calibration.json and
// scenes.csv and prints the verdicts.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/output_path.h"
#include "core/errors.h"
#include "core/share_dir.h"
#include "eval/calibration.h"
#include "eval/paper_production.h"
#include "sim/scene_config.h"

namespace stowsim::apps {

/// The exit code of a calibration that ran but whose verdicts do not all
/// pass, under --require-pass.
constexpr int kVerdictsFailed = 3;

Command AddCalibrateCommand(CLI::App& root) {
  struct Options {
    eval::CalibrateOptions calibrate;
    std::string out;
    std::string paper = StowsimRoot() + "/config/paper_production.yaml";
    bool require_pass = false;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "calibrate",
      "Hold datasets against the paper's real production statistics (DESIGN.md §6a,\n"
      "docs/generating.md \"The calibration report\"). Per scene family (datasets of one family\n"
      "pool) and strategy: Production C_avg and Viol against the reconstructed and the true\n"
      "meshes, the strategy mix, GCU and items per scene (quantiles), production replay success\n"
      "and the Oracle's Cov_5 against the reconstruction, each with a 95 % bootstrap interval\n"
      "over scenes, beside the paper's figure (--paper) and with a verdict by its rules for the\n"
      "families it lists (default, high_clutter). Writes OUT/calibration.md, calibration.json\n"
      "and scenes.csv; prints the verdicts. Exit codes: 0 it ran (whatever the verdicts; with\n"
      "--require-pass: and every verdict passed), 2 bad input, 1 other failure, 3 with\n"
      "--require-pass when some verdict fails or has no data.");
  cmd->add_option("--data", opt->calibrate.data_dirs,
                  "dataset directory (repeatable; must be voxelized)")
      ->required();
  cmd->add_option("--out", opt->out, "report directory (created if missing)")->required();
  cmd->add_option("--paper", opt->paper,
                  "the paper's figures and the verdict rules (config/paper_production.yaml)")
      ->capture_default_str();
  cmd->add_option("--bootstrap", opt->calibrate.bootstrap,
                  "bootstrap resamples of the scenes for the 95 % intervals (0: none)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", opt->calibrate.seed, "seed of the bootstrap")->capture_default_str();
  cmd->add_option("--threads", opt->calibrate.threads,
                  "worker threads for the cost evaluation and the bootstrap (results do not "
                  "depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--require-pass", opt->require_pass,
                "exit with code 3 unless every verdict passes");
  cmd->add_flag("--allow-mixed-versions", opt->calibrate.allow_mixed_versions,
                "hold datasets of different data versions (docs/dataset.md) together instead "
                "of refusing them");
  cmd->add_flag("--quiet", opt->quiet, "no progress bars on stderr");
  return {cmd, [opt] {
            // Every input is checked before the scoring starts.
            const eval::PaperProduction paper = eval::LoadPaperProduction(opt->paper);
            if (std::filesystem::exists(opt->out) && !std::filesystem::is_directory(opt->out)) {
              ThrowInputError(opt->out, "--out", opt->out, "must be a directory");
            }
            opt->calibrate.progress = !opt->quiet;
            const eval::Calibration calibration = eval::Calibrate(opt->calibrate, paper);
            CreateOutputDirectory(opt->out + "/calibration.md", "--out");
            const eval::CalibrationFiles files = eval::WriteCalibration(calibration, opt->out);
            std::printf("%s", eval::FormatCalibrationSummary(calibration).c_str());
            std::printf("report: %s (also %s, %s)\n", files.markdown.c_str(), files.json.c_str(),
                        files.csv.c_str());
            return opt->require_pass && !calibration.counts.all_pass() ? kVerdictsFailed : 0;
          }};
}

}  // namespace stowsim::apps
