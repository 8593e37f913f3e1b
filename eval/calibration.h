#pragma once
/// @file `stowsim calibrate`: synthetic datasets held against the paper's real
/// production statistics (DESIGN.md §6a, config/paper_production.yaml,
/// docs/generating.md "The calibration report").
///
/// Scoring is eval::Evaluate's, with only its built-in rows: per episode the
/// Production row (the executed critical pose, with its stored replay
/// verdict) and the Oracle row (the 5 lowest-cost lines of the episode's
/// strategy in its true affordance set) are costed against the reconstructed
/// and the true meshes. Per scene family (several datasets of one family pool
/// together) and strategy group (Direct, Corner, Wall, All) the report gives
///   scenes                        count (paper: its cycle counts)
///   strategy mix                  share of the family's scenes per strategy
///   Production C_avg, Viol        mean C_total (cm) and share of scenes with a
///                                 violation, against the reconstruction and
///                                 against the true meshes
///   Production replay success     share of the scenes with a stored replay
///                                 verdict whose replay succeeded
///   Oracle Cov_5 (reconstruction) share of scenes with one of the Oracle's 5
///                                 below C_total 1.0
///   GCU and items per scene       min, p10, p25, median, p75, p90, max
///                                 (internal::Quantile), and the share of
///                                 scenes with GCU > 0.5 (All only)
/// each with a 95 % percentile bootstrap interval over the family's scenes
/// (internal::BootstrapIntervals: scenes resampled with replacement; a
/// per-strategy cell is computed on the resampled scenes of its strategy), the
/// paper's figure where its row has one, and, for a family the paper file
/// lists, a verdict judged on the value (not the interval) by the file's rules.
/// Deterministic: the same inputs and seed give the same report whatever
/// `threads` is.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/option_checks.h"
#include "eval/evaluation.h"
#include "eval/paper_production.h"

namespace stowsim::eval {

/// One episode as the calibration report sees it (a row of scenes.csv).
struct CalibrationScene {
  std::string dataset;  ///< its dataset directory
  uint64_t episode = 0;
  std::string family;  ///< the dataset's scene family
  validator::Strategy strategy = validator::Strategy::kDirect;
  double gcu = 0;
  int items = 0;
  /// Production: C_total (cm) and violation of the executed critical pose,
  /// per CostAgainst.
  std::array<double, kNumCostAgainst> production_cost{};
  std::array<bool, kNumCostAgainst> production_violation{};
  bool oracle_cov5 = false;            ///< against the reconstruction
  std::optional<bool> replay_success;  ///< the stored production replay; none without replay
};

/// The scenes of an Evaluation made with its Production and Oracle rows (K 5).
/// Throws std::invalid_argument when it lacks either row.
std::vector<CalibrationScene> CalibrationScenes(const Evaluation& evaluation);

enum class Verdict {
  kNone,  ///< no rule applies
  kPass,
  kFail,
  kNoData,  ///< a rule applies but the statistic is undefined here (counts as not passing)
};
/// Their names (the tables' verdict column): Name(v) (core/enum_names.h).
inline constexpr EnumName<Verdict> kVerdictNames[] = {{Verdict::kNone, ""},
                                                      {Verdict::kPass, "pass"},
                                                      {Verdict::kFail, "FAIL"},
                                                      {Verdict::kNoData, "no data"}};
constexpr const auto& EnumNames(Verdict) { return kVerdictNames; }

/// How a cell's value reads.
enum class CellUnit {
  kCount,  ///< a number of scenes or items
  kCm,     ///< C_total
  kShare,  ///< a fraction of scenes, shown in percent
  kCov,    ///< Cov_5, a fraction shown as such (as the paper does)
  kGcu,    ///< gross cube utilisation, a fraction of the bin volume
};
/// Their names (calibration.json's `unit`): Name(u) (core/enum_names.h).
inline constexpr EnumName<CellUnit> kCellUnitNames[] = {{CellUnit::kCount, "count"},
                                                        {CellUnit::kCm, "cm"},
                                                        {CellUnit::kShare, "share"},
                                                        {CellUnit::kCov, "fraction"},
                                                        {CellUnit::kGcu, "gcu"}};
constexpr const auto& EnumNames(CellUnit) { return kCellUnitNames; }

/// One statistic of one strategy group of one family.
struct CalibrationCell {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

  std::string statistic;       ///< id, e.g. "production_c_avg_reconstructed", "gcu_p10"
  std::string label;           ///< e.g. "Production C_avg, reconstruction"
  int group = kAllStrategies;  ///< strategy group (paper_production.h)
  CellUnit unit = CellUnit::kShare;
  double value = kNone;  ///< NaN: undefined on these scenes (e.g. no scene of the strategy)
  double ci_low = kNone, ci_high = kNone;  ///< 95 % bootstrap interval; NaN: none
  double paper = kNone;                    ///< the paper row's figure, in the cell's unit
  std::string rule;                        ///< e.g. "within ±0.15 cm"; "" = no rule
  Verdict verdict = Verdict::kNone;
};

/// How many verdicts and how they came out.
struct VerdictCounts {
  int verdicts = 0, pass = 0, fail = 0, no_data = 0;
  bool all_pass() const { return pass == verdicts; }
};

/// The report of one scene family.
struct FamilyCalibration {
  std::string family;
  std::vector<std::string> datasets;  ///< its dataset directories
  int scenes = 0;
  /// The paper row it is held against (PaperProduction::rows; nullopt: the
  /// file lists no such family, and the cells have no paper figure or verdict).
  std::optional<PaperRow> paper;
  std::vector<CalibrationCell> cells;
  VerdictCounts counts;
};

struct Calibration {
  std::string paper_file;
  int bootstrap = 0;  ///< resamples
  uint64_t seed = 0;
  std::vector<std::string> datasets;
  PaperRules rules;
  std::vector<FamilyCalibration> families;  ///< in order of first appearance in the datasets
  std::vector<CalibrationScene> scenes;     ///< in dataset order, then episode order
  /// Families of the paper file without any scene here.
  std::vector<std::string> families_without_data;
  VerdictCounts counts;  ///< over every family
};

struct CalibrateOptions {
  std::vector<std::string> data_dirs;  ///< datasets with perception (`stowsim voxelize`)
  int bootstrap = 1000;                ///< resamples (0: no intervals)
  uint64_t seed = 0;                   ///< the bootstrap's
  int threads = 1;
  bool progress = false;  ///< progress bars on stderr
  /// Scores datasets of different data versions together instead of refusing
  /// them (EvaluateOptions::allow_mixed_versions).
  bool allow_mixed_versions = false;
};

/// The options that cannot run, named by flag ("--threads = 0, must be >=
/// 1"): no dataset, a bootstrap count outside [0, 1000000], threads < 1, a
/// dataset given twice (by its canonical path); none for valid options.
OptionChecks CheckCalibrateOptions(const CalibrateOptions& options);

/// Scores the datasets with eval::Evaluate (Production and Oracle, K 5, no
/// prediction file, no replay of rows) and reduces them with
/// CalibrateScenes. Throws InputError for no dataset, a dataset given twice,
/// a bootstrap count or thread count out of range, and whatever Evaluate
/// refuses (e.g. an episode without perception).
Calibration Calibrate(const CalibrateOptions& options, const PaperProduction& paper);

/// The report of `scenes` (grouped by family in order of first appearance)
/// against `paper`. `datasets` and the options only describe the run, except
/// bootstrap, seed and threads. Throws InputError for a bootstrap or thread
/// count out of range.
Calibration CalibrateScenes(std::vector<CalibrationScene> scenes,
                            const std::vector<std::string>& datasets, const PaperProduction& paper,
                            const CalibrateOptions& options);

/// The cell of `family` with `statistic` and `group`; nullptr when none.
const CalibrationCell* FindCell(const FamilyCalibration& family, const std::string& statistic,
                                int group);

/// calibration.md: a table per family (statistic, strategy, value, 95 % CI,
/// paper, rule, verdict) with its "N of M verdicts pass" line, then the
/// overall line.
std::string FormatCalibrationMarkdown(const Calibration& calibration);
/// What `stowsim calibrate` prints: per family the cells with a verdict as a
/// fixed-width table and its summary line, then the overall line.
std::string FormatCalibrationSummary(const Calibration& calibration);
/// calibration.json: the same as the Markdown (NaN as null).
std::string FormatCalibrationJson(const Calibration& calibration);
/// scenes.csv: one row per scene.
std::string FormatCalibrationScenesCsv(const Calibration& calibration);

/// The paths WriteCalibration wrote.
struct CalibrationFiles {
  std::string markdown, json, csv;
};
/// Writes calibration.md, calibration.json and scenes.csv into `out_dir`
/// (created if missing), each atomically.
CalibrationFiles WriteCalibration(const Calibration& calibration, const std::string& out_dir);

}  // namespace stowsim::eval
