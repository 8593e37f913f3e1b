// The calibration report on a generated dataset (eval/calibration.h): on a
// small dataset (8 default episodes with perception and physics replay, made
// once per build tree) every cell's value equals an independent recomputation
// from the shards: production cost and violation with validator::EvaluateCost
// against the reconstruction (generator::CostGeometryFromPerception) and the
// true meshes (validator::CostGeometryFromScene), the Oracle's top 5 from
// generator::LinesByCost, the mix, GCU, items and the stored replay verdicts;
// scenes.csv, calibration.json and calibration.md hold the same; datasets of
// one family pool into one table; a dataset given twice and a dataset without
// perception are refused; the same bootstrap seed gives the same intervals
// whatever the thread count, another seed others, and each interval contains
// its point estimate. The rest of the report's rules, on hand-made scenes, are
// in calibration_test.cc. The sanitizer job leaves this suite out
// (scripts/test.sh): generating its dataset under ASan took three minutes, and
// generate_test runs the same generation there.
#include "core/share_dir.h"
#include "eval/calibration.h"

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
#include "tests/eval/calibration_support.h"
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

TEST(CalibrationTest, EveryCellEqualsAnIndependentRecomputationFromTheShards) {
  const std::string dir = DefaultDataset();
  const std::vector<Recomputed> expected = Recompute(dir);
  const Calibration c = Calibrate(testing::CalibrationOptions({dir}),
                                  LoadPaperProduction(testing::PaperProductionPath()));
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
  const Calibration c = Calibrate(testing::CalibrationOptions({dir}, 50),
                                  LoadPaperProduction(testing::PaperProductionPath()));
  const std::string out = ::testing::TempDir() + "/calibration_files_" + std::to_string(getpid());
  fs::remove_all(out);
  const CalibrationFiles files = WriteCalibration(c, out + "/nested");
  for (const std::string& p : {files.markdown, files.json, files.csv}) {
    EXPECT_TRUE(fs::exists(p)) << p;
  }
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(files.json));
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
  const std::string csv = testing::ReadText(files.csv);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(c.scenes.size()) + 1);
  EXPECT_THAT(csv, ::testing::StartsWith("dataset,episode,family,strategy,gcu,items,"));
  const std::string md = testing::ReadText(files.markdown);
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
  const Calibration one = Calibrate(testing::CalibrationOptions({dir}, 0),
                                    LoadPaperProduction(testing::PaperProductionPath()));
  const Calibration two = Calibrate(testing::CalibrationOptions({dir, copy}, 0),
                                    LoadPaperProduction(testing::PaperProductionPath()));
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
  const PaperProduction paper = LoadPaperProduction(testing::PaperProductionPath());
  try {
    Calibrate(testing::CalibrationOptions({dir, dir + "/"}), paper);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "command line: --data = " + dir + "/, is given twice (its scenes would count twice)");
  }
  const std::string bare = CachedDataset("no_perception", "sparse", 1, 3, false, false);
  try {
    Calibrate(testing::CalibrationOptions({bare}), paper);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("episode 0.perception = (missing)"));
    EXPECT_THAT(e.what(), HasSubstr("stowsim voxelize --data " + bare));
  }
}

// ---- the bootstrap ----

TEST(CalibrationTest, TheSameSeedGivesTheSameIntervalsWhateverTheThreads) {
  const std::string dir = DefaultDataset();
  const PaperProduction paper = LoadPaperProduction(testing::PaperProductionPath());
  CalibrateOptions o = testing::CalibrationOptions({dir}, 300);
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
}  // namespace
}  // namespace stowsim::eval
