#include "validator/metrics.h"

#include <cassert>
#include <cmath>
#include <limits>

#include "validator/dbscan.h"

namespace stowsim::validator {

double MeanPairwiseDistance(const std::vector<Eigen::Vector3d>& points) {
  const size_t n = points.size();
  if (n < 2) return 0;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) sum += (points[i] - points[j]).norm();
  }
  return sum / (0.5 * static_cast<double>(n) * static_cast<double>(n - 1));
}

SceneMetrics ComputeSceneMetrics(const SceneInput& input) {
  assert(input.candidate_tips_B.size() == input.candidate_valid.size());
  SceneMetrics m;
  m.strategy = input.strategy;
  m.missing = input.missing;
  m.has_prediction = !input.missing && !input.top_k.empty();
  m.replay_top1 = input.replay_top1;
  m.replay_best_of_5 = input.replay_best_of_5;
  if (m.has_prediction) {
    m.top1_cost = input.top_k.front().cost;
    m.top1_violation = input.top_k.front().violation;
    for (size_t r = 0; r < input.top_k.size(); ++r) {
      if (input.top_k[r].cost < kValidCost) {
        m.first_valid_rank = static_cast<int>(r) + 1;
        break;
      }
    }
  } else {
    m.top1_violation = true;  // a missing prediction is a failure
  }
  if (input.missing) return m;
  m.num_candidates = static_cast<int>(input.candidate_tips_B.size());
  if (m.num_candidates > 0) {
    m.sigma_tip_cm = 100.0 * MeanPairwiseDistance(input.candidate_tips_B);
    m.modes = CountClusters(Dbscan(input.candidate_tips_B, kModeEps, kModeMinPoints));
    int valid = 0;
    for (bool v : input.candidate_valid) valid += v ? 1 : 0;
    m.valid_fraction = static_cast<double>(valid) / m.num_candidates;
  }
  return m;
}

MetricsSummary Summarize(const std::vector<SceneMetrics>& scenes) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  MetricsSummary s;
  s.scenes = static_cast<int>(scenes.size());
  double cost_sum = 0, sigma_sum = 0, modes_sum = 0, valid_sum = 0;
  int replay_top1 = 0, replay_best = 0;
  std::array<int, kMaxCoverageK> covered{};
  for (const SceneMetrics& m : scenes) {
    if (m.missing) ++s.missing;
    if (m.has_prediction) {
      ++s.scored;
      cost_sum += m.top1_cost;
    }
    if (m.top1_violation) ++s.violations;
    for (int k = 1; k <= kMaxCoverageK; ++k) covered[k - 1] += m.covered(k) ? 1 : 0;
    if (m.num_candidates > 0) {
      ++s.multimodal_scenes;
      sigma_sum += m.sigma_tip_cm;
      modes_sum += m.modes;
      valid_sum += m.valid_fraction;
    }
    if (m.replay_top1.has_value() || m.replay_best_of_5.has_value()) {
      ++s.replay_scenes;
      replay_top1 += m.replay_top1.value_or(false) ? 1 : 0;
      replay_best += m.replay_best_of_5.value_or(false) ? 1 : 0;
    }
  }
  const auto ratio = [kNaN](double num, int den) { return den > 0 ? num / den : kNaN; };
  s.c_avg = ratio(cost_sum, s.scored);
  s.viol = ratio(s.violations, s.scenes);
  for (int k = 0; k < kMaxCoverageK; ++k) s.cov[k] = ratio(covered[k], s.scenes);
  s.sigma_tip_cm = ratio(sigma_sum, s.multimodal_scenes);
  s.modes = ratio(modes_sum, s.multimodal_scenes);
  s.valid_fraction = ratio(valid_sum, s.multimodal_scenes);
  s.replay_top1 = ratio(replay_top1, s.replay_scenes);
  s.replay_best_of_5 = ratio(replay_best, s.replay_scenes);
  return s;
}

MetricsTable Tabulate(const std::vector<SceneMetrics>& scenes) {
  MetricsTable t;
  std::array<std::vector<SceneMetrics>, kNumStrategies> groups;
  for (const SceneMetrics& m : scenes) groups[static_cast<int>(m.strategy)].push_back(m);
  for (int s = 0; s < kNumStrategies; ++s) t.by_strategy[s] = Summarize(groups[s]);
  t.overall = Summarize(scenes);
  return t;
}

}  // namespace stowsim::validator
