#pragma once
/// @file The paper's real production statistics (config/paper_production.yaml,
/// DESIGN.md §6a): the published Production rows, the rows derived from them,
/// which scene family is held against which row, and the calibration report's
/// verdict rules (eval/calibration.h, docs/generating.md "The calibration
/// report").
///
/// A published row gives its cycle counts and C_avg (cm, against meshes
/// reconstructed from one RGB-D view) per strategy and, where the table has
/// the column, Viol (percent of cycles). A derived row is `from` minus
/// `minus`, a subset of `from`'s cycles: per strategy s
///   n_d = n_from − n_minus
///   C_d = (n_from · C_from − n_minus · C_minus) / n_d
///   V_d = (n_from · V_from − n_minus · V_minus) / n_d  (0 when V_from = 0,
///         whatever V_minus: a subset of cycles without violation has none)
/// and its All is the cycle-weighted mean of its strategies. A published
/// row's All is its `all` figure where given, else the same weighted mean.
///
/// Tested in tests/eval/calibration_test.cc.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "validator/static_cost.h"

namespace stowsim::eval {

/// Strategy groups of the calibration tables: the three strategies in
/// validator::Strategy order, then All.
constexpr int kNumStrategyGroups = validator::kNumStrategies + 1;
constexpr int kAllStrategies = validator::kNumStrategies;  ///< the group index of All
/// "Direct", "Corner", "Wall" or "All".
const char* StrategyGroupName(int group);

/// One row of real production figures, published or derived.
struct PaperRow {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

  std::string name;         ///< the row's key in the file ("july_all")
  std::string description;  ///< what the cycles are, in words
  /// "tab:main_results, row Production" for a published row; for a derived
  /// one "july_all minus july_high_clutter".
  std::string source;
  bool derived = false;
  std::array<int, validator::kNumStrategies> cycles{};  ///< per strategy
  /// C_avg per strategy group (cm); NaN where the paper gives none (or a
  /// derived strategy has no cycle).
  std::array<double, kNumStrategyGroups> c_avg_cm{kUnknown, kUnknown, kUnknown, kUnknown};
  /// Viol per strategy group (percent of cycles); NaN where unknown.
  std::array<double, kNumStrategyGroups> viol_pct{kUnknown, kUnknown, kUnknown, kUnknown};

  int total_cycles() const;
  /// The share of the cycles in `group` (a strategy; 1 for All), in [0, 1].
  double mix(int group) const;
};

/// A scene family and the paper row it is held against, with its own limits.
struct PaperFamily {
  std::string family;       ///< the shards' family attribute ("default")
  int row = 0;              ///< index into PaperProduction::rows
  double viol_max_pct = 0;  ///< Production Viol (reconstruction, All) must be <= this
  /// When set: every episode's GCU must be above this (high_clutter's 0.5).
  double gcu_above = std::numeric_limits<double>::quiet_NaN();
};

/// The verdict rules shared by every family of the file.
struct PaperRules {
  /// Production C_avg (reconstruction) per strategy within
  /// ±max(c_avg_relative · paper, c_avg_absolute_cm) of the paper's.
  double c_avg_relative = 0.25, c_avg_absolute_cm = 0.15;
  double mix_points = 5;            ///< strategy mix within ± this many points
  double oracle_cov5_min = 0.9;     ///< the Oracle's Cov_5 (reconstruction) per strategy
  double replay_success_min = 0.9;  ///< production replay success (All)
};

struct PaperProduction {
  std::string file;  ///< where it was read from (messages, the report)
  std::vector<PaperRow> rows;
  std::vector<PaperFamily> families;
  PaperRules rules;

  /// The family entry for `family`; nullptr when the file holds none.
  const PaperFamily* FamilyOf(const std::string& family) const;
};

/// Reads and checks config/paper_production.yaml (its comments describe the
/// layout). Throws InputError "<file>: <field> = <value>, <rule>" for the first
/// bad field: unreadable or invalid YAML, an unknown key, a missing field, a
/// value of the wrong type, a negative count or C_avg, a Viol outside [0, 100],
/// a row name given twice, a derivation naming an unknown or a derived row (or
/// the same row twice), a subset with more cycles of a strategy than the row
/// it is taken from, a derivation that leaves no cycle or a negative figure, a
/// family given twice or naming an unknown row, and a rule out of range.
PaperProduction LoadPaperProduction(const std::string& path);
/// The same from YAML text; `file` names it in messages.
PaperProduction ParsePaperProduction(const std::string& text, const std::string& file);

}  // namespace stowsim::eval
