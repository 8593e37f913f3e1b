// The evaluation metrics (validator/metrics.h) on tiny synthetic scenes whose
// values are computed by hand in the comments.
#include "validator/metrics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

using V = Eigen::Vector3d;

SceneInput Scene(Strategy s, std::vector<RankedCost> top_k) {
  SceneInput in;
  in.strategy = s;
  in.top_k = std::move(top_k);
  return in;
}

TEST(MetricsTest, TopOneCostViolationAndCoverage) {
  // Three Direct scenes and one Wall scene:
  //   A: top-1 0.5 (valid)                     -> first valid rank 1
  //   B: 2.0 (violation), 3.0, 0.9             -> rank 3
  //   C: 1.0 (not valid: the threshold is strict), 4.0 -> none
  //   D (Wall): 1.5, 1.2, 1.1, 1.05, 1.01, 0.2 -> rank 6
  std::vector<SceneMetrics> m;
  m.push_back(ComputeSceneMetrics(Scene(Strategy::kDirect, {{0.5, false}})));
  m.push_back(
      ComputeSceneMetrics(Scene(Strategy::kDirect, {{2.0, true}, {3.0, false}, {0.9, false}})));
  m.push_back(ComputeSceneMetrics(Scene(Strategy::kDirect, {{1.0, false}, {4.0, true}})));
  m.push_back(ComputeSceneMetrics(Scene(
      Strategy::kWall,
      {{1.5, false}, {1.2, false}, {1.1, false}, {1.05, false}, {1.01, false}, {0.2, false}})));
  EXPECT_EQ(m[0].first_valid_rank, 1);
  EXPECT_EQ(m[1].first_valid_rank, 3);
  EXPECT_EQ(m[2].first_valid_rank, 0);
  EXPECT_EQ(m[3].first_valid_rank, 6);

  const MetricsTable t = Tabulate(m);
  const MetricsSummary& d = t.by_strategy[static_cast<int>(Strategy::kDirect)];
  EXPECT_EQ(d.scenes, 3);
  EXPECT_DOUBLE_EQ(d.c_avg, (0.5 + 2.0 + 1.0) / 3);  // 1.1667
  EXPECT_EQ(d.violations, 1);
  EXPECT_DOUBLE_EQ(d.viol, 1.0 / 3);
  EXPECT_DOUBLE_EQ(d.cov_k(1), 1.0 / 3);
  EXPECT_DOUBLE_EQ(d.cov_k(2), 1.0 / 3);
  EXPECT_DOUBLE_EQ(d.cov_k(3), 2.0 / 3);
  EXPECT_DOUBLE_EQ(d.cov_k(10), 2.0 / 3);
  EXPECT_TRUE(std::isnan(t.by_strategy[static_cast<int>(Strategy::kCorner)].c_avg));
  EXPECT_EQ(t.by_strategy[static_cast<int>(Strategy::kCorner)].scenes, 0);

  const MetricsSummary& all = t.overall;
  EXPECT_EQ(all.scenes, 4);
  EXPECT_DOUBLE_EQ(all.c_avg, (0.5 + 2.0 + 1.0 + 1.5) / 4);  // 1.25
  EXPECT_DOUBLE_EQ(all.viol, 0.25);
  EXPECT_DOUBLE_EQ(all.cov_k(1), 0.25);
  EXPECT_DOUBLE_EQ(all.cov_k(3), 0.5);
  EXPECT_DOUBLE_EQ(all.cov_k(5), 0.5);
  EXPECT_DOUBLE_EQ(all.cov_k(6), 0.75);
}

TEST(MetricsTest, MissingSceneIsAFailureWithoutCost) {
  // One valid scene (0.4) and one missing: C_avg over the scored scene only,
  // Viol and Cov over both.
  std::vector<SceneMetrics> m;
  m.push_back(ComputeSceneMetrics(Scene(Strategy::kCorner, {{0.4, false}})));
  SceneInput missing = Scene(Strategy::kCorner, {});
  missing.missing = true;
  m.push_back(ComputeSceneMetrics(missing));
  const MetricsSummary s = Summarize(m);
  EXPECT_EQ(s.scenes, 2);
  EXPECT_EQ(s.missing, 1);
  EXPECT_EQ(s.scored, 1);
  EXPECT_DOUBLE_EQ(s.c_avg, 0.4);
  EXPECT_EQ(s.violations, 1);
  EXPECT_DOUBLE_EQ(s.viol, 0.5);
  EXPECT_DOUBLE_EQ(s.cov_k(5), 0.5);
  EXPECT_EQ(s.multimodal_scenes, 0);
  EXPECT_TRUE(std::isnan(s.sigma_tip_cm));
}

TEST(MetricsTest, SigmaModesAndValidFraction) {
  // Candidates: 5 tips at x = 0, 1, 2, 3, 4 mm (a cluster), 5 at y = 20 cm
  // spaced 1 mm (a second cluster), and 1 isolated (noise, not counted): N_m = 2.
  SceneInput in = Scene(Strategy::kDirect, {{0.1, false}});
  for (int i = 0; i < 5; ++i) in.candidate_tips_B.push_back(V(0.001 * i, 0, 0));
  for (int i = 0; i < 5; ++i) in.candidate_tips_B.push_back(V(0.001 * i, 0.2, 0));
  in.candidate_tips_B.push_back(V(0, 0, 0.5));
  for (int i = 0; i < 11; ++i) in.candidate_valid.push_back(i % 2 == 0);  // 6 of 11 valid
  const SceneMetrics m = ComputeSceneMetrics(in);
  EXPECT_EQ(m.num_candidates, 11);
  EXPECT_EQ(m.modes, 2);
  EXPECT_DOUBLE_EQ(m.valid_fraction, 6.0 / 11);
  EXPECT_NEAR(m.sigma_tip_cm, 100.0 * MeanPairwiseDistance(in.candidate_tips_B), 1e-12);
}

TEST(MetricsTest, MeanPairwiseDistanceByHand) {
  // A 3-4-5 triangle: pairs 3, 4, 5 cm -> mean 4 cm.
  EXPECT_DOUBLE_EQ(MeanPairwiseDistance({V(0, 0, 0), V(0.03, 0, 0), V(0, 0.04, 0)}), 0.04);
  EXPECT_DOUBLE_EQ(MeanPairwiseDistance({V(1, 2, 3)}), 0.0);
  EXPECT_DOUBLE_EQ(MeanPairwiseDistance({}), 0.0);
  SceneInput in = Scene(Strategy::kWall, {{0.0, false}});
  in.candidate_tips_B = {V(0, 0, 0), V(0.03, 0, 0), V(0, 0.04, 0)};
  in.candidate_valid = {true, true, false};
  const SceneMetrics m = ComputeSceneMetrics(in);
  EXPECT_DOUBLE_EQ(m.sigma_tip_cm, 4.0);
  EXPECT_EQ(m.modes, 0) << "3 points are fewer than min 5: all noise";
  EXPECT_DOUBLE_EQ(m.valid_fraction, 2.0 / 3);
}

TEST(MetricsTest, MultiModalAggregateIsMeanOverScenesWithCandidates) {
  // Scene 1: sigma 4 cm, 0 modes, valid 2/3. Scene 2: 5 tips 1 mm apart on a line
  // (pairs: 4 at 1 mm, 3 at 2, 2 at 3, 1 at 4 -> 20 mm / 10 = 0.2 cm), 1 mode, all
  // valid. Scene 3: no candidates (excluded). Means: sigma 2.1, N_m 0.5, Cov 5/6.
  std::vector<SceneMetrics> m;
  SceneInput a = Scene(Strategy::kDirect, {{0.0, false}});
  a.candidate_tips_B = {V(0, 0, 0), V(0.03, 0, 0), V(0, 0.04, 0)};
  a.candidate_valid = {true, true, false};
  m.push_back(ComputeSceneMetrics(a));
  SceneInput b = Scene(Strategy::kDirect, {{0.0, false}});
  for (int i = 0; i < 5; ++i) b.candidate_tips_B.push_back(V(0.001 * i, 0, 0));
  b.candidate_valid.assign(5, true);
  m.push_back(ComputeSceneMetrics(b));
  EXPECT_NEAR(m.back().sigma_tip_cm, 0.2, 1e-12);
  m.push_back(ComputeSceneMetrics(Scene(Strategy::kDirect, {{0.0, false}})));
  const MetricsSummary s = Summarize(m);
  EXPECT_EQ(s.multimodal_scenes, 2);
  EXPECT_NEAR(s.sigma_tip_cm, 2.1, 1e-12);
  EXPECT_DOUBLE_EQ(s.modes, 0.5);
  EXPECT_DOUBLE_EQ(s.valid_fraction, (2.0 / 3 + 1.0) / 2);
}

TEST(MetricsTest, ReplayRatesOverScenesWithVerdicts) {
  // Verdicts: (top1 ok, best5 ok), (fail, ok), (none): top-1 1/2, best-of-5 2/2.
  std::vector<SceneMetrics> m(3);
  m[0].replay_top1 = true;
  m[0].replay_best_of_5 = true;
  m[1].replay_top1 = false;
  m[1].replay_best_of_5 = true;
  const MetricsSummary s = Summarize(m);
  EXPECT_EQ(s.replay_scenes, 2);
  EXPECT_DOUBLE_EQ(s.replay_top1, 0.5);
  EXPECT_DOUBLE_EQ(s.replay_best_of_5, 1.0);
  SceneInput in = Scene(Strategy::kDirect, {{0.3, false}});
  in.replay_top1 = false;
  EXPECT_EQ(ComputeSceneMetrics(in).replay_top1, std::optional<bool>(false));
}

}  // namespace
}  // namespace stowsim::validator
