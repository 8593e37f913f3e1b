// The bootstrap intervals of the evaluation's tables (eval/evaluation.h,
// AddBootstrapIntervals) on synthetic evaluations whose true values are known:
// reproducible from their seed whatever the threads, every row on the same
// resamples, about 95 % coverage of the true value, narrower with more scenes,
// and shown in the report's files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/rng.h"
#include "eval/evaluation.h"
#include "eval/report.h"

namespace stowsim::eval {
namespace {

using validator::MetricsSummary;
using validator::SceneMetrics;
using validator::Strategy;

/// One split of `n` scenes and one method "M" (K 5) whose top-1 is valid with
/// probability `p_valid` (then at rank 1; otherwise it violates and nothing is
/// valid), with C_total uniform in [0, 2) cm, N_m uniform in {1, 2, 3} and the
/// strategy i mod 3; the same metrics against both kinds of mesh.
Evaluation Synthetic(int n, double p_valid, uint64_t seed) {
  Rng rng(seed);
  Evaluation e;
  EvaluatedMethod m;
  m.name = "M";
  m.k = 5;
  m.candidates = 10;
  Split main;
  main.name = "main";
  for (int i = 0; i < n; ++i) {
    EvaluatedScene scene;
    scene.episode = static_cast<uint64_t>(i);
    scene.strategy = static_cast<Strategy>(i % 3);
    e.scenes.push_back(scene);
    SceneMetrics s;
    s.strategy = scene.strategy;
    s.has_prediction = true;
    s.top1_cost = 2 * rng.Uniform();
    const bool valid = rng.Uniform() < p_valid;
    s.top1_violation = !valid;
    s.first_valid_rank = valid ? 1 : 0;
    s.num_candidates = 10;
    s.modes = static_cast<int>(rng.UniformInt(1, 3));
    s.sigma_tip_cm = 5 * rng.Uniform();
    s.valid_fraction = valid ? 0.5 : 0.0;
    for (auto& against : m.scenes) against.push_back(s);
    main.scenes.push_back(i);
  }
  e.methods.push_back(m);
  e.splits.push_back(main);
  return e;
}

bool SameIntervals(const Interval& a, const Interval& b) {
  return a.low == b.low && a.high == b.high;
}

TEST(IntervalsTest, TheSameSeedGivesTheSameIntervalsWhateverTheThreads) {
  Evaluation a = Synthetic(60, 0.7, 1), b = a, c = a;
  AddBootstrapIntervals(&a, 300, 5, 1);
  AddBootstrapIntervals(&b, 300, 5, 4);
  AddBootstrapIntervals(&c, 300, 6, 1);
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    const TableIntervals &x = *IntervalsOf(a, 0, 0, against), &y = *IntervalsOf(b, 0, 0, against);
    for (int st = 0; st < validator::kNumStrategies; ++st) {
      EXPECT_TRUE(SameIntervals(x.by_strategy[st].c_avg, y.by_strategy[st].c_avg));
      EXPECT_TRUE(SameIntervals(x.by_strategy[st].cov[4], y.by_strategy[st].cov[4]));
    }
    EXPECT_TRUE(SameIntervals(x.overall.viol, y.overall.viol));
    EXPECT_TRUE(SameIntervals(x.overall.modes, y.overall.modes));
    EXPECT_TRUE(SameIntervals(x.overall.sigma_tip_cm, y.overall.sigma_tip_cm));
  }
  EXPECT_FALSE(SameIntervals(IntervalsOf(a, 0, 0, CostAgainst::kReconstructed)->overall.c_avg,
                             IntervalsOf(c, 0, 0, CostAgainst::kReconstructed)->overall.c_avg))
      << "another seed, other resamples";
  EXPECT_EQ(a.bootstrap, 300);
  EXPECT_EQ(a.bootstrap_seed, 5u);
}

TEST(IntervalsTest, EveryRowIsResampledOnTheSameScenes) {
  Evaluation e = Synthetic(50, 0.6, 2);
  e.methods.push_back(e.methods[0]);
  e.methods[1].name = "M again";
  AddBootstrapIntervals(&e, 200, 9, 2);
  const TableIntervals &a = *IntervalsOf(e, 0, 0, CostAgainst::kReconstructed),
                       &b = *IntervalsOf(e, 1, 0, CostAgainst::kReconstructed);
  EXPECT_TRUE(SameIntervals(a.overall.c_avg, b.overall.c_avg));
  EXPECT_TRUE(SameIntervals(a.overall.viol, b.overall.viol));
  EXPECT_TRUE(SameIntervals(a.by_strategy[1].cov[0], b.by_strategy[1].cov[0]));
}

TEST(IntervalsTest, TheyCoverTheTrueValueInAbout95PercentOfSamples) {
  // 200 independent synthetic test sets of 80 scenes, each with its own
  // bootstrap: the true Viol (0.3), Cov_5 (0.7) and C_avg (1.0) should fall
  // inside about 95 % of the intervals. A percentile bootstrap of a mean
  // undercovers slightly at this size (about 94 %); with 200 sets the count's
  // standard deviation is about 1.6 points, so [88 %, 99 %] fails only a
  // broken interval (too narrow, too wide or off centre).
  const int sets = 200;
  int viol = 0, cov = 0, cost = 0;
  for (int t = 0; t < sets; ++t) {
    Evaluation e = Synthetic(80, 0.7, 1000 + static_cast<uint64_t>(t));
    AddBootstrapIntervals(&e, 200, static_cast<uint64_t>(t), 2);
    const SummaryIntervals& all = IntervalsOf(e, 0, 0, CostAgainst::kTrue)->overall;
    viol += all.viol.low <= 0.3 && 0.3 <= all.viol.high;
    cov += all.cov[4].low <= 0.7 && 0.7 <= all.cov[4].high;
    cost += all.c_avg.low <= 1.0 && 1.0 <= all.c_avg.high;
  }
  for (int covered : {viol, cov, cost}) {
    EXPECT_GE(covered, 176) << covered << " of " << sets;
    EXPECT_LE(covered, 198) << covered << " of " << sets;
  }
}

TEST(IntervalsTest, FourTimesTheScenesHalveTheWidth) {
  Evaluation small = Synthetic(100, 0.7, 3), large = Synthetic(400, 0.7, 4);
  AddBootstrapIntervals(&small, 500, 1, 2);
  AddBootstrapIntervals(&large, 500, 1, 2);
  const auto width = [](const Evaluation& e) {
    const Interval& i = IntervalsOf(e, 0, 0, CostAgainst::kTrue)->overall.viol;
    return i.high - i.low;
  };
  // The width of a proportion's interval is about 4 sqrt(p (1 - p) / n): 0.18 at 100.
  EXPECT_NEAR(width(small), 4 * std::sqrt(0.21 / 100), 0.05);
  EXPECT_NEAR(width(large) / width(small), 0.5, 0.15);
}

TEST(IntervalsTest, NoResamplesNoIntervals) {
  Evaluation e = Synthetic(10, 0.5, 5);
  AddBootstrapIntervals(&e, 100, 1, 1);
  AddBootstrapIntervals(&e, 0, 1, 1);
  EXPECT_EQ(IntervalsOf(e, 0, 0, CostAgainst::kTrue), nullptr);
  EXPECT_EQ(e.bootstrap, 0);
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(IntervalsTest, TheReportShowsThemInBracketsAndInMetricsJson) {
  Evaluation e = Synthetic(40, 0.7, 6);
  AddBootstrapIntervals(&e, 200, 3, 2);
  const std::string dir = ::testing::TempDir() + "/intervals_report";
  std::filesystem::remove_all(dir);
  const ReportFiles f = WriteReport(e, dir);
  const TableIntervals& t = *IntervalsOf(e, 0, 0, CostAgainst::kReconstructed);
  const MetricsSummary all = TabulateSplit(e, 0, 0, CostAgainst::kReconstructed).overall;
  char cell[96];
  std::snprintf(cell, sizeof cell, "%.2f (%d) [%.2f, %.2f]", all.viol, all.violations,
                t.overall.viol.low, t.overall.viol.high);
  EXPECT_NE(Read(f.tables_md).find(cell), std::string::npos) << cell;
  EXPECT_NE(Read(f.index_html).find(cell), std::string::npos) << cell;
  EXPECT_NE(Read(f.tables_md).find("200 resamples, seed 3"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(Read(f.metrics_json));
  EXPECT_EQ(j["bootstrap"]["resamples"], 200);
  const nlohmann::json& ci = j["splits"][0]["results"]["reconstructed"]["M"]["All"]["ci95"];
  EXPECT_DOUBLE_EQ(ci["viol"][0].get<double>(), t.overall.viol.low);
  EXPECT_DOUBLE_EQ(ci["viol"][1].get<double>(), t.overall.viol.high);
  EXPECT_DOUBLE_EQ(ci["cov_k"]["5"][1].get<double>(), t.overall.cov[4].high);
  EXPECT_DOUBLE_EQ(ci["n_m"][0].get<double>(), t.overall.modes.low);
  // The terminal table keeps the point values only.
  EXPECT_EQ(FormatMainTableText(e, 0, CostAgainst::kReconstructed).find('['), std::string::npos);
}

}  // namespace
}  // namespace stowsim::eval
