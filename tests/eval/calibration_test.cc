// The calibration report (eval/calibration.h, eval/paper_production.h):
//   - on a small generated dataset (8 default episodes with perception and
//     physics replay, made once per build tree) every cell's value equals an
//     independent recomputation from the shards: production cost and violation
//     with validator::EvaluateCost against the reconstruction
//     (generator::CostGeometryFromPerception) and the true meshes
//     (validator::CostGeometryFromScene), the Oracle's top 5 from
//     generator::LinesByCost, the mix, GCU, items and the stored replay
//     verdicts; scenes.csv, calibration.json and calibration.md hold the same;
//   - datasets of one family pool into one table; a dataset given twice and a
//     dataset without perception are refused;
//   - the bootstrap: the same seed gives the same intervals (whatever the
//     thread count), another seed others; each interval contains its point
//     estimate; a statistic with zero spread has a zero-width interval;
//     Quantile is numpy's linear interpolation;
//   - verdicts follow the file's rules on hand-made scenes (boundaries of the
//     C_avg tolerance, the mix, Viol, Cov_5, the GCU limit, "no data" without
//     replay), and a family the file does not list gets figures only;
//   - the derived row of the real config/paper_production.yaml is the paper's
//     778 GCU <= 0.5 cycles: 0.56 / 1.17 / 1.18 cm and 55 / 30 / 15 %;
//   - a malformed figures file is refused with the field, value and rule.
#include "eval/calibration.h"
#include "core/share_dir.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "eval/internal/bootstrap.h"
#include "eval/paper_production.h"
#include "generator/affordances.h"
#include "generator/generate.h"
#include "generator/perceive.h"
#include "io/dataset.h"
#include "sim/scene_config.h"
#include "tests/testing/cached_dataset.h"
#include "validator/metrics.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace stowsim::eval {
namespace {

namespace fs = std::filesystem;
using io::Episode;
using ::testing::HasSubstr;
using validator::Strategy;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string PaperPath() {
  return std::string(STOWSIM_SOURCE_ROOT) + "/config/paper_production.yaml";
}

/// A dataset of `config` shared by the test processes (testing::CachedDataset).
std::string CachedDataset(const std::string& name, const std::string& config, int episodes,
                          uint64_t seed, bool perceive, bool replay) {
  generator::GenerateOptions o = testing::FamilyOptions(config, episodes, seed);
  o.perceive = perceive;
  o.replay = replay;
  return testing::CachedDataset("calibration_test_" + name, o);
}

std::string DefaultDataset() { return CachedDataset("default", "default", 8, 6, true, true); }

/// One scene recomputed from the shard alone.
struct Recomputed {
  Strategy strategy = Strategy::kDirect;
  double gcu = 0;
  int items = 0;
  double cost[2] = {0, 0};  // reconstruction, true meshes
  bool violation[2] = {false, false};
  bool cov5 = false;
  std::optional<bool> replay;
};

std::vector<Recomputed> Recompute(const std::string& dir) {
  const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
  std::vector<Recomputed> out;
  for (const std::string& shard : io::ListShards(dir)) {
    for (const Episode& ep : io::ReadShard(shard)) {
      const validator::CostField recon(
          generator::CostGeometryFromPerception(ep.perception.value(), ep.scene.pod));
      const validator::CostField truth(validator::CostGeometryFromScene(ep.scene));
      Recomputed r;
      r.strategy = ep.strategy;
      r.gcu = ep.scene.gcu;
      r.items = static_cast<int>(ep.scene.items.size());
      const validator::CostField* fields[2] = {&recon, &truth};
      for (int g = 0; g < 2; ++g) {
        const validator::CostBreakdown b =
            validator::EvaluateCost(*fields[g], blade, ep.critical().placement, ep.strategy);
        r.cost[g] = b.total;
        r.violation[g] = b.violation;
      }
      const std::vector<int> lines = generator::LinesByCost(ep.affordances, ep.strategy);
      for (size_t i = 0; i < std::min<size_t>(5, lines.size()); ++i) {
        const BladePlacement p = generator::PlacementOf(ep.affordances[lines[i]]);
        r.cov5 = r.cov5 || validator::EvaluateCost(recon, blade, p, ep.strategy).total < 1.0;
      }
      if (ep.replay) r.replay = ep.replay->success();
      out.push_back(r);
    }
  }
  return out;
}

/// numpy's default quantile, written out separately from internal::Quantile.
double NumpyQuantile(std::vector<double> v, double q) {
  if (v.empty()) return kNan;
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * q;
  const double lo = v[static_cast<size_t>(std::floor(h))];
  const double hi = v[static_cast<size_t>(std::ceil(h))];
  return lo + (h - std::floor(h)) * (hi - lo);
}

/// The expected value of cell (statistic, group) over `all`.
double Expected(const std::string& statistic, int group, const std::vector<Recomputed>& all) {
  std::vector<const Recomputed*> g;
  for (const Recomputed& r : all) {
    if (group == kAllStrategies || static_cast<int>(r.strategy) == group) g.push_back(&r);
  }
  const auto mean = [&g](const std::function<double(const Recomputed&)>& f) {
    if (g.empty()) return kNan;
    double sum = 0;
    for (const Recomputed* r : g) sum += f(*r);
    return sum / static_cast<double>(g.size());
  };
  if (statistic == "scenes") return static_cast<double>(g.size());
  if (statistic == "strategy_mix") return static_cast<double>(g.size()) / all.size();
  if (statistic == "production_c_avg_reconstructed") {
    return mean([](const Recomputed& r) { return r.cost[0]; });
  }
  if (statistic == "production_c_avg_true")
    return mean([](const Recomputed& r) { return r.cost[1]; });
  if (statistic == "production_viol_reconstructed") {
    return mean([](const Recomputed& r) { return r.violation[0] ? 1.0 : 0.0; });
  }
  if (statistic == "production_viol_true") {
    return mean([](const Recomputed& r) { return r.violation[1] ? 1.0 : 0.0; });
  }
  if (statistic == "oracle_cov5_reconstructed") {
    return mean([](const Recomputed& r) { return r.cov5 ? 1.0 : 0.0; });
  }
  if (statistic == "production_replay_success") {
    int n = 0, ok = 0;
    for (const Recomputed* r : g) {
      if (!r->replay) continue;
      ++n;
      ok += *r->replay ? 1 : 0;
    }
    return n > 0 ? static_cast<double>(ok) / n : kNan;
  }
  if (statistic == "gcu_share_above_0.5") {
    return mean([](const Recomputed& r) { return r.gcu > 0.5 ? 1.0 : 0.0; });
  }
  const std::map<std::string, double> quantiles = {{"min", 0},      {"p10", 0.1},  {"p25", 0.25},
                                                   {"median", 0.5}, {"p75", 0.75}, {"p90", 0.9},
                                                   {"max", 1}};
  for (const char* prefix : {"gcu_", "items_"}) {
    if (statistic.rfind(prefix, 0) != 0) continue;
    const auto q = quantiles.find(statistic.substr(std::string(prefix).size()));
    if (q == quantiles.end()) break;
    std::vector<double> v;
    for (const Recomputed* r : g) v.push_back(prefix[0] == 'g' ? r->gcu : r->items);
    return NumpyQuantile(v, q->second);
  }
  ADD_FAILURE() << "no recomputation for statistic " << statistic;
  return kNan;
}

void ExpectSame(double actual, double expected, const std::string& what) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what << " = " << actual << ", expected undefined";
  } else {
    EXPECT_NEAR(actual, expected, 1e-9) << what;
  }
}

CalibrateOptions Options(std::vector<std::string> dirs, int bootstrap = 200) {
  CalibrateOptions o;
  o.data_dirs = std::move(dirs);
  o.bootstrap = bootstrap;
  o.seed = 17;
  o.threads = 2;
  return o;
}

TEST(CalibrationTest, EveryCellEqualsAnIndependentRecomputationFromTheShards) {
  const std::string dir = DefaultDataset();
  const std::vector<Recomputed> expected = Recompute(dir);
  const Calibration c = Calibrate(Options({dir}), LoadPaperProduction(PaperPath()));
  ASSERT_EQ(c.families.size(), 1u);
  const FamilyCalibration& f = c.families[0];
  EXPECT_EQ(f.family, "default");
  EXPECT_EQ(f.datasets, std::vector<std::string>({dir}));
  ASSERT_EQ(f.scenes, static_cast<int>(expected.size()));
  ASSERT_TRUE(f.paper.has_value());
  EXPECT_EQ(f.paper->name, "july_low_clutter");
  // 4 scene counts, 3 mix shares, 4 x (2 C_avg + 2 Viol + replay + Cov_5),
  // 7 GCU quantiles and the share above 0.5, 7 item quantiles.
  EXPECT_EQ(f.cells.size(), 4u + 3u + 24u + 8u + 7u);
  for (const CalibrationCell& cell : f.cells) {
    ExpectSame(cell.value, Expected(cell.statistic, cell.group, expected),
               cell.statistic + " " + StrategyGroupName(cell.group));
  }
  // The per-scene rows (scenes.csv) are the recomputed scenes.
  ASSERT_EQ(c.scenes.size(), expected.size());
  bool some_replay = false;
  for (size_t i = 0; i < expected.size(); ++i) {
    const CalibrationScene& s = c.scenes[i];
    EXPECT_EQ(s.dataset, dir);
    EXPECT_EQ(s.episode, i);
    EXPECT_EQ(s.strategy, expected[i].strategy);
    EXPECT_EQ(s.items, expected[i].items);
    EXPECT_EQ(s.oracle_cov5, expected[i].cov5) << i;
    EXPECT_EQ(s.replay_success, expected[i].replay) << i;
    some_replay = some_replay || s.replay_success.has_value();
    for (int g = 0; g < 2; ++g) {
      EXPECT_NEAR(s.production_cost[g], expected[i].cost[g], 1e-9) << i;
      EXPECT_EQ(s.production_violation[g], expected[i].violation[g]) << i;
    }
  }
  EXPECT_TRUE(some_replay) << "the dataset was made with replay";
}

TEST(CalibrationTest, TheFilesHoldTheSameFigures) {
  const std::string dir = DefaultDataset();
  const Calibration c = Calibrate(Options({dir}, 50), LoadPaperProduction(PaperPath()));
  const std::string out = ::testing::TempDir() + "/calibration_files_" + std::to_string(getpid());
  fs::remove_all(out);
  const CalibrationFiles files = WriteCalibration(c, out + "/nested");
  for (const std::string& p : {files.markdown, files.json, files.csv}) {
    EXPECT_TRUE(fs::exists(p)) << p;
  }
  const nlohmann::json j = nlohmann::json::parse(ReadText(files.json));
  ASSERT_EQ(j["families"].size(), 1u);
  const nlohmann::json& cells = j["families"][0]["cells"];
  ASSERT_EQ(cells.size(), c.families[0].cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    const CalibrationCell& cell = c.families[0].cells[i];
    EXPECT_EQ(cells[i]["statistic"], cell.statistic);
    EXPECT_EQ(cells[i]["strategy"], StrategyGroupName(cell.group));
    if (std::isfinite(cell.value)) {
      EXPECT_DOUBLE_EQ(cells[i]["value"].get<double>(), cell.value);
    } else {
      EXPECT_TRUE(cells[i]["value"].is_null());
    }
    if (cell.verdict != Verdict::kNone) {
      EXPECT_EQ(cells[i]["verdict"], Name(cell.verdict));
    }
  }
  EXPECT_EQ(j["summary"]["verdicts"], c.counts.verdicts);
  EXPECT_EQ(j["summary"]["pass"], c.counts.pass);
  const std::string csv = ReadText(files.csv);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(c.scenes.size()) + 1);
  EXPECT_THAT(csv, ::testing::StartsWith("dataset,episode,family,strategy,gcu,items,"));
  const std::string md = ReadText(files.markdown);
  EXPECT_THAT(md, HasSubstr("## default: 8 scenes, held against july_low_clutter"));
  EXPECT_THAT(md, HasSubstr("| statistic | strategy | value | 95 % CI | paper | rule | verdict |"));
  EXPECT_THAT(md, HasSubstr(std::to_string(c.counts.pass) + " of " +
                            std::to_string(c.counts.verdicts) + " verdicts pass"));
  // Nothing but the three files (no temporary left behind).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(out + "/nested")) entries += e.is_regular_file();
  EXPECT_EQ(entries, 3);
  fs::remove_all(out);
}

TEST(CalibrationTest, DatasetsOfOneFamilyPool) {
  const std::string dir = DefaultDataset();
  const std::string copy = ::testing::TempDir() + "/calibration_copy_" + std::to_string(getpid());
  fs::remove_all(copy);
  fs::copy(dir, copy, fs::copy_options::recursive);
  const Calibration one = Calibrate(Options({dir}, 0), LoadPaperProduction(PaperPath()));
  const Calibration two = Calibrate(Options({dir, copy}, 0), LoadPaperProduction(PaperPath()));
  fs::remove_all(copy);
  ASSERT_EQ(two.families.size(), 1u);
  EXPECT_EQ(two.families[0].datasets, std::vector<std::string>({dir, copy}));
  EXPECT_EQ(two.families[0].scenes, 2 * one.families[0].scenes);
  // The same scenes twice: every mean and share is unchanged.
  for (const char* statistic : {"strategy_mix", "production_c_avg_reconstructed",
                                "production_viol_true", "oracle_cov5_reconstructed"}) {
    for (int g = 0; g < kNumStrategyGroups; ++g) {
      const CalibrationCell* a = FindCell(one.families[0], statistic, g);
      const CalibrationCell* b = FindCell(two.families[0], statistic, g);
      if (a == nullptr) continue;  // the mix has no All
      ASSERT_NE(b, nullptr);
      ExpectSame(b->value, a->value, statistic);
    }
  }
}

TEST(CalibrationTest, RefusesADatasetGivenTwiceOrWithoutPerception) {
  const std::string dir = DefaultDataset();
  const PaperProduction paper = LoadPaperProduction(PaperPath());
  try {
    Calibrate(Options({dir, dir + "/"}), paper);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "command line: --data = " + dir + "/, is given twice (its scenes would count twice)");
  }
  const std::string bare = CachedDataset("no_perception", "sparse", 1, 3, false, false);
  try {
    Calibrate(Options({bare}), paper);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("episode 0.perception = (missing)"));
    EXPECT_THAT(e.what(), HasSubstr("stowsim voxelize --data " + bare));
  }
}

// ---- the bootstrap ----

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

TEST(CalibrationTest, TheSameSeedGivesTheSameIntervalsWhateverTheThreads) {
  const std::string dir = DefaultDataset();
  const PaperProduction paper = LoadPaperProduction(PaperPath());
  CalibrateOptions o = Options({dir}, 300);
  const Calibration a = Calibrate(o, paper);
  o.threads = 1;
  const Calibration b = CalibrateScenes(a.scenes, a.datasets, paper, o);
  o.seed = 18;
  const Calibration other = CalibrateScenes(a.scenes, a.datasets, paper, o);
  const auto& ca = a.families.at(0).cells;
  const auto& cb = b.families.at(0).cells;
  const auto& co = other.families.at(0).cells;
  ASSERT_EQ(ca.size(), cb.size());
  int differ = 0, intervals = 0;
  for (size_t i = 0; i < ca.size(); ++i) {
    const std::string what = ca[i].statistic + " " + StrategyGroupName(ca[i].group);
    ExpectSame(cb[i].ci_low, ca[i].ci_low, what);
    ExpectSame(cb[i].ci_high, ca[i].ci_high, what);
    differ += ca[i].ci_low != co[i].ci_low || ca[i].ci_high != co[i].ci_high;
    if (!std::isfinite(ca[i].ci_low)) continue;
    ++intervals;
    EXPECT_LE(ca[i].ci_low, ca[i].value) << what;
    EXPECT_GE(ca[i].ci_high, ca[i].value) << what;
  }
  EXPECT_GT(intervals, 20);
  EXPECT_GT(differ, 0) << "another seed draws other resamples";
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
  const PaperProduction paper = LoadPaperProduction(PaperPath());
  std::vector<CalibrationScene> scenes = DefaultScenes();
  scenes.push_back(Scene("high_clutter", Strategy::kWall, 0.2, 0.6));
  scenes.push_back(Scene("high_clutter", Strategy::kWall, 0.2, 0.5));  // not above 0.5
  scenes.push_back(Scene("sparse", Strategy::kDirect, 0.1, 0.1));
  const Calibration c = CalibrateScenes(scenes, {"data"}, paper, Options({}, 100));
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
  const PaperProduction paper = LoadPaperProduction(PaperPath());
  const Calibration c = CalibrateScenes(DefaultScenes(), {"data"}, paper, Options({}, 10));
  EXPECT_EQ(c.families_without_data, std::vector<std::string>({"high_clutter"}));
  EXPECT_THAT(FormatCalibrationMarkdown(c),
              HasSubstr("Families of the paper file without scenes here: high_clutter."));
}

// ---- the paper's figures file ----

TEST(PaperProductionTest, TheDerivedRowIsTheJulyCyclesWithLowClutter) {
  const PaperProduction p = LoadPaperProduction(PaperPath());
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
  std::string text = ReadText(PaperPath());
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
