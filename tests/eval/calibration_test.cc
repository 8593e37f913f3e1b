// The calibration report's rules (eval/calibration.h, eval/paper_production.h)
// on hand-made scenes; the report on a generated dataset is
// calibration_dataset_test.cc.
//   - the bootstrap: a statistic with zero spread has a zero-width interval;
//     Quantile is numpy's linear interpolation;
//   - verdicts follow the file's rules on hand-made scenes (boundaries of the
//     C_avg tolerance, the mix, Viol, Cov_5, the GCU limit, "no data" without
//     replay), and a family the file does not list gets figures only;
//   - the derived row of the real config/paper_production.yaml is the paper's
//     778 GCU <= 0.5 cycles: 0.56 / 1.17 / 1.18 cm and 55 / 30 / 15 %;
//   - a malformed figures file is refused with the field, value and rule.
#include "eval/calibration.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "eval/internal/bootstrap.h"
#include "eval/paper_production.h"
#include "tests/eval/calibration_support.h"
#include "validator/metrics.h"

namespace stowsim::eval {
namespace {

using ::testing::HasSubstr;
using validator::Strategy;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
TEST(CalibrationTest, QuantileIsNumpysLinearInterpolation) {
  EXPECT_DOUBLE_EQ(internal::Quantile({4, 1, 3, 2}, 0.1), 1.3);  // numpy.quantile
  EXPECT_DOUBLE_EQ(internal::Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(internal::Quantile({4, 1, 3, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(internal::Quantile({4, 1, 3, 2}, 1), 4);
  EXPECT_DOUBLE_EQ(internal::Quantile({7}, 0.9), 7);
  EXPECT_TRUE(std::isnan(internal::Quantile({}, 0.5)));
}

TEST(CalibrationTest, ZeroSpreadGivesAZeroWidthInterval) {
  const std::vector<internal::Interval> iv =
      internal::BootstrapIntervals(10, 100, 3, 2, [](const std::vector<size_t>& sample) {
        return std::vector<double>{0.37, static_cast<double>(sample.size()), kNan};
      });
  ASSERT_EQ(iv.size(), 3u);
  EXPECT_EQ(iv[0].low, 0.37);
  EXPECT_EQ(iv[0].high, 0.37);
  EXPECT_EQ(iv[1].low, 10);
  EXPECT_EQ(iv[1].high, 10);
  EXPECT_TRUE(std::isnan(iv[2].low) && std::isnan(iv[2].high)) << "undefined in every resample";
}

// ---- verdicts on hand-made scenes ----

CalibrationScene Scene(const std::string& family, Strategy s, double cost, double gcu = 0.3) {
  CalibrationScene x;
  x.dataset = "data-" + family;
  x.family = family;
  x.strategy = s;
  x.gcu = gcu;
  x.items = 5;
  x.production_cost = {cost, cost};
  x.oracle_cov5 = true;
  return x;
}

/// 11 Direct (C 0.625), 6 Corner (C 1.5, one not covered by the Oracle), 3
/// Wall (C 1.25): mix 55 / 30 / 15 %, one Direct violation (5 %), no replay.
std::vector<CalibrationScene> DefaultScenes() {
  std::vector<CalibrationScene> s;
  for (int i = 0; i < 11; ++i) s.push_back(Scene("default", Strategy::kDirect, 0.625));
  for (int i = 0; i < 6; ++i) s.push_back(Scene("default", Strategy::kCorner, 1.5));
  for (int i = 0; i < 3; ++i) s.push_back(Scene("default", Strategy::kWall, 1.25));
  s[0].production_violation[0] = true;
  s[11].oracle_cov5 = false;
  return s;
}

Verdict VerdictOf(const FamilyCalibration& f, const std::string& statistic, int group) {
  const CalibrationCell* c = FindCell(f, statistic, group);
  return c == nullptr ? Verdict::kNone : c->verdict;
}

TEST(CalibrationTest, VerdictsFollowTheRules) {
  const PaperProduction paper = LoadPaperProduction(testing::PaperProductionPath());
  std::vector<CalibrationScene> scenes = DefaultScenes();
  scenes.push_back(Scene("high_clutter", Strategy::kWall, 0.2, 0.6));
  scenes.push_back(Scene("high_clutter", Strategy::kWall, 0.2, 0.5));  // not above 0.5
  scenes.push_back(Scene("sparse", Strategy::kDirect, 0.1, 0.1));
  const Calibration c =
      CalibrateScenes(scenes, {"data"}, paper, testing::CalibrationOptions({}, 100));
  ASSERT_EQ(c.families.size(), 3u);
  const FamilyCalibration& d = c.families[0];
  const int kD = 0, kC = 1, kW = 2;
  for (int g : {kD, kC, kW}) EXPECT_EQ(VerdictOf(d, "strategy_mix", g), Verdict::kPass) << g;
  // Direct: |0.625 - 0.561| <= 0.15; Corner: |1.5 - 1.168| > 0.25 * 1.168; Wall within 0.29.
  EXPECT_EQ(VerdictOf(d, "production_c_avg_reconstructed", kD), Verdict::kPass);
  EXPECT_EQ(VerdictOf(d, "production_c_avg_reconstructed", kC), Verdict::kFail);
  EXPECT_EQ(VerdictOf(d, "production_c_avg_reconstructed", kW), Verdict::kPass);
  EXPECT_EQ(VerdictOf(d, "production_c_avg_reconstructed", kAllStrategies), Verdict::kNone);
  EXPECT_EQ(FindCell(d, "production_c_avg_reconstructed", kC)->rule, "within ±0.29 cm");
  EXPECT_EQ(FindCell(d, "production_c_avg_reconstructed", kD)->rule, "within ±0.15 cm");
  EXPECT_EQ(VerdictOf(d, "production_viol_reconstructed", kAllStrategies), Verdict::kFail);
  EXPECT_EQ(VerdictOf(d, "production_viol_true", kAllStrategies), Verdict::kNone);
  EXPECT_EQ(VerdictOf(d, "production_replay_success", kAllStrategies), Verdict::kNoData);
  EXPECT_EQ(VerdictOf(d, "oracle_cov5_reconstructed", kD), Verdict::kPass);
  EXPECT_EQ(VerdictOf(d, "oracle_cov5_reconstructed", kC), Verdict::kFail);
  EXPECT_EQ(VerdictOf(d, "gcu_min", kAllStrategies), Verdict::kNone) << "default has no GCU rule";
  EXPECT_EQ(d.counts.verdicts, 11);
  EXPECT_EQ(d.counts.pass, 7);
  EXPECT_EQ(d.counts.fail, 3);
  EXPECT_EQ(d.counts.no_data, 1);
  EXPECT_FALSE(d.counts.all_pass());
  // The paper's figures beside the values.
  EXPECT_NEAR(FindCell(d, "strategy_mix", kD)->paper, 430.0 / 778, 1e-12);
  EXPECT_EQ(FindCell(d, "scenes", kAllStrategies)->paper, 778);
  EXPECT_EQ(FindCell(d, "production_viol_reconstructed", kAllStrategies)->paper, 0);
  EXPECT_TRUE(std::isnan(FindCell(d, "production_c_avg_true", kD)->paper));
  // Zero spread, zero width: no Wall violation, every Direct Oracle covered,
  // Direct C_avg always 0.625.
  for (const auto& [statistic, group] :
       std::vector<std::pair<std::string, int>>{{"production_viol_reconstructed", kW},
                                                {"oracle_cov5_reconstructed", kD},
                                                {"production_c_avg_reconstructed", kD}}) {
    const CalibrationCell* cell = FindCell(d, statistic, group);
    EXPECT_EQ(cell->ci_low, cell->value) << statistic;
    EXPECT_EQ(cell->ci_high, cell->value) << statistic;
  }

  const FamilyCalibration& h = c.families[1];
  EXPECT_EQ(h.family, "high_clutter");
  EXPECT_EQ(VerdictOf(h, "gcu_min", kAllStrategies), Verdict::kFail);
  EXPECT_EQ(FindCell(h, "gcu_min", kAllStrategies)->rule, "> 0.5 in every episode");
  // No Direct scene: its C_avg is undefined, so its verdict has no data.
  EXPECT_EQ(VerdictOf(h, "production_c_avg_reconstructed", kD), Verdict::kNoData);
  EXPECT_EQ(VerdictOf(h, "production_c_avg_reconstructed", kW), Verdict::kPass);  // 0.2 vs 0.22
  EXPECT_EQ(FindCell(h, "production_viol_reconstructed", kAllStrategies)->rule, "≤ 5 %");

  const FamilyCalibration& s = c.families[2];
  EXPECT_EQ(s.family, "sparse");
  EXPECT_FALSE(s.paper.has_value());
  EXPECT_EQ(s.counts.verdicts, 0);
  for (const CalibrationCell& cell : s.cells) {
    EXPECT_EQ(cell.verdict, Verdict::kNone);
    EXPECT_TRUE(std::isnan(cell.paper));
  }
  EXPECT_EQ(c.counts.verdicts, d.counts.verdicts + h.counts.verdicts);
  EXPECT_TRUE(c.families_without_data.empty());
}

TEST(CalibrationTest, PaperFamiliesWithoutScenesAreListed) {
  const PaperProduction paper = LoadPaperProduction(testing::PaperProductionPath());
  const Calibration c =
      CalibrateScenes(DefaultScenes(), {"data"}, paper, testing::CalibrationOptions({}, 10));
  EXPECT_EQ(c.families_without_data, std::vector<std::string>({"high_clutter"}));
  EXPECT_THAT(FormatCalibrationMarkdown(c),
              HasSubstr("Families of the paper file without scenes here: high_clutter."));
}

// ---- the paper's figures file ----

TEST(PaperProductionTest, TheDerivedRowIsTheJulyCyclesWithLowClutter) {
  const PaperProduction p = LoadPaperProduction(testing::PaperProductionPath());
  ASSERT_EQ(p.rows.size(), 3u);
  const PaperRow& all = p.rows[0];
  EXPECT_EQ(all.source, "tab:main_results, row Production");
  EXPECT_EQ(all.total_cycles(), 1000);
  EXPECT_EQ(p.rows[1].source, "tab:gcu_results, row Production");
  EXPECT_EQ(p.rows[1].total_cycles(), 222);
  const PaperRow& low = p.rows[2];
  EXPECT_EQ(low.name, "july_low_clutter");
  EXPECT_TRUE(low.derived);
  EXPECT_EQ(low.source, "july_all minus july_high_clutter");
  EXPECT_EQ(low.cycles, (std::array<int, 3>{430, 231, 117}));
  EXPECT_NEAR(low.c_avg_cm[0], 0.56, 0.01);
  EXPECT_NEAR(low.c_avg_cm[1], 1.17, 0.01);
  EXPECT_NEAR(low.c_avg_cm[2], 1.18, 0.01);
  EXPECT_NEAR(100 * low.mix(0), 55, 1);
  EXPECT_NEAR(100 * low.mix(1), 30, 1);
  EXPECT_NEAR(100 * low.mix(2), 15, 1);
  for (int g = 0; g < kNumStrategyGroups; ++g) EXPECT_EQ(low.viol_pct[g], 0) << g;
  // The high-clutter row's mix, from its counts: 35.1 / 25.7 / 39.2 %.
  EXPECT_NEAR(100 * p.rows[1].mix(0), 35.1, 0.05);
  EXPECT_NEAR(100 * p.rows[1].mix(2), 39.2, 0.05);
  EXPECT_TRUE(std::isnan(p.rows[1].viol_pct[kAllStrategies])) << "tab:gcu_results has no Viol";
  ASSERT_EQ(p.families.size(), 2u);
  EXPECT_EQ(p.FamilyOf("default")->row, 2);
  EXPECT_EQ(p.FamilyOf("default")->viol_max_pct, 2);
  EXPECT_EQ(p.FamilyOf("high_clutter")->row, 1);
  EXPECT_EQ(p.FamilyOf("high_clutter")->viol_max_pct, 5);
  EXPECT_EQ(p.FamilyOf("high_clutter")->gcu_above, 0.5);
  EXPECT_EQ(p.FamilyOf("sparse"), nullptr);
  EXPECT_EQ(p.rules.c_avg_relative, 0.25);
  EXPECT_EQ(p.rules.c_avg_absolute_cm, 0.15);
  EXPECT_EQ(p.rules.mix_points, 5);
  EXPECT_EQ(p.rules.oracle_cov5_min, 0.9);
  EXPECT_EQ(p.rules.replay_success_min, 0.9);
}

/// The real file with `from` (which must occur exactly once) replaced by `to`.
std::string RealFileWith(const std::string& from, const std::string& to) {
  std::string text = testing::ReadText(testing::PaperProductionPath());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " occurs twice";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParsePaperProduction(text, "paper.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PaperProductionTest, RefusesAnUnknownKey) {
  EXPECT_EQ(ErrorOf(RealFileWith("rules:\n", "rules:\n  mix_pionts: 5\n")),
            "paper.yaml: rules.mix_pionts = 5, unknown field (known: c_avg_absolute_cm, "
            "c_avg_relative, mix_points, oracle_cov5_min, replay_success_min)");
  EXPECT_THAT(ErrorOf(RealFileWith("cycles: {direct: 78,", "cylces: {direct: 78,")),
              HasSubstr("paper.yaml: rows[1].cylces = {direct: 78, corner: 57, wall: 87}, "
                        "unknown field"));
}

TEST(PaperProductionTest, RefusesAMissingField) {
  EXPECT_EQ(ErrorOf(RealFileWith("  mix_points: 5 ", "  # mix_points: 5 ")),
            "paper.yaml: rules.mix_points = (missing), is required");
  EXPECT_EQ(ErrorOf(RealFileWith("{direct: 78, corner: 57, wall: 87}", "{direct: 78, corner: 57}")),
            "paper.yaml: rows[1].cycles.wall = (missing), is required");
  EXPECT_EQ(ErrorOf(RealFileWith("    source: \"tab:gcu_results, row Production\"\n", "")),
            "paper.yaml: rows[1].source = (missing), is required");
}

TEST(PaperProductionTest, RefusesAValueOfTheWrongType) {
  EXPECT_EQ(ErrorOf(RealFileWith("direct: 508", "direct: many")),
            "paper.yaml: rows[0].cycles.direct = many, must be a number");
  EXPECT_EQ(ErrorOf(RealFileWith("direct: 508", "direct: 508.5")),
            "paper.yaml: rows[0].cycles.direct = 508.5, must be an integer");
  EXPECT_EQ(ErrorOf(RealFileWith("corner: 2.29", "corner: [2.29]")),
            "paper.yaml: rows[1].c_avg_cm.corner = [2.29], must be a number");
}

TEST(PaperProductionTest, RefusesANegativeCountOrCost) {
  EXPECT_EQ(ErrorOf(RealFileWith("direct: 78", "direct: -3")),
            "paper.yaml: rows[1].cycles.direct = -3, must be >= 0");
  EXPECT_EQ(ErrorOf(RealFileWith("direct: 1.01", "direct: -1.01")),
            "paper.yaml: rows[1].c_avg_cm.direct = -1.01, must be >= 0");
  EXPECT_EQ(ErrorOf(RealFileWith("viol_pct: {direct: 0,", "viol_pct: {direct: 120,")),
            "paper.yaml: rows[0].viol_pct.direct = 120, must be in [0, 100]");
}

TEST(PaperProductionTest, RefusesASubsetLargerThanTheWhole) {
  EXPECT_EQ(ErrorOf(RealFileWith("corner: 57", "corner: 300")),
            "paper.yaml: rows[1].cycles.corner = 300, must be <= 288, july_all's (rows[2] takes "
            "july_high_clutter as a subset of july_all)");
  // Figures that cannot both hold: the rest of the Direct cycles would cost less than 0.
  EXPECT_THAT(ErrorOf(RealFileWith("direct: 1.01", "direct: 5")),
              HasSubstr("paper.yaml: rows[2].derive = from july_all minus july_high_clutter, gives "
                        "c_avg_cm.direct = -0.16"));
}

TEST(PaperProductionTest, RefusesAnUnknownReference) {
  EXPECT_EQ(ErrorOf(RealFileWith("row: july_low_clutter", "row: july_low")),
            "paper.yaml: families[0].row = july_low, must name a row of rows (known: july_all, "
            "july_high_clutter, july_low_clutter)");
  EXPECT_EQ(ErrorOf(RealFileWith("minus: july_high_clutter", "minus: july_hc")),
            "paper.yaml: rows[2].derive.minus = july_hc, must name a row of rows (known: "
            "july_all, july_high_clutter, july_low_clutter)");
  EXPECT_EQ(ErrorOf(RealFileWith("minus: july_high_clutter", "minus: july_low_clutter")),
            "paper.yaml: rows[2].derive.minus = july_low_clutter, must name a published row "
            "(one with source and cycles), not a derived one");
  EXPECT_EQ(ErrorOf(RealFileWith("minus: july_high_clutter", "minus: july_all")),
            "paper.yaml: rows[2].derive.minus = july_all, must differ from derive.from");
}

TEST(PaperProductionTest, RefusesRepeatsFiguresOfADerivedRowAndBadRules) {
  EXPECT_EQ(ErrorOf(RealFileWith("{family: high_clutter,", "{family: default,")),
            "paper.yaml: families[1].family = default, is given twice (each family is held "
            "against one row)");
  EXPECT_EQ(ErrorOf(RealFileWith("derive: {from: july_all",
                                 "cycles: {direct: 1, corner: 1, wall: 1}\n"
                                 "    derive: {from: july_all")),
            "paper.yaml: rows[2].cycles = (given), must not be given with derive: a derived "
            "row's figures are computed from its rows' counts");
  EXPECT_EQ(ErrorOf(RealFileWith("oracle_cov5_min: 0.9", "oracle_cov5_min: 1.5")),
            "paper.yaml: rules.oracle_cov5_min = 1.5, must be in [0, 1]");
  EXPECT_EQ(ErrorOf(RealFileWith("\"tab:gcu_results, row Production\"", "the GCU table")),
            "paper.yaml: rows[1].source = \"the GCU table\", must name the paper's table and "
            "row, as \"tab:main_results, row Production\"");
  EXPECT_EQ(ErrorOf(""), "paper.yaml: file = (empty), must hold rows, families and rules");
  try {
    LoadPaperProduction("/nonexistent/paper.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "/nonexistent/paper.yaml: file = (unreadable), must be a readable paper figures file");
  }
}

}  // namespace
}  // namespace stowsim::eval
