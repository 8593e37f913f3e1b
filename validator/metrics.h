#pragma once
/// @file The paper's evaluation metrics (DESIGN.md §6, docs/metrics.md), as pure
/// functions on plain structs: no file I/O, no cost evaluation.
///
/// Per scene the caller supplies the C_total (cm) and violation flag of each of
/// the method's ranked top-K predictions and the tip positions (bin frame B, m)
/// and validity of its candidates; this file reduces them to
///
///   C_avg    mean C_total of the top-1 prediction (cm)
///   Viol     fraction of scenes whose top-1 prediction violates (some phi_e < -m_e)
///   Cov_K    fraction of scenes with at least one of the top K valid (C_total < 1.0),
///            K = 1 .. kMaxCoverageK
///   sigma    mean pairwise tip distance of the candidates (cm)
///   N_m      DBSCAN clusters of the candidate tips (eps 3 cm, min 5, noise not counted)
///   Cov      mean fraction of the candidates that are valid (the multi-modality table's "Cov")
///
/// aggregated per strategy and overall. A scene without any prediction (an
/// episode a prediction file missed, admitted with --allow-missing, or a method
/// that returned nothing) counts as a failure: not covered at any K and a
/// violation; it has no cost, so C_avg is over the scenes that have one.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "validator/static_cost.h"

namespace stowsim::validator {

constexpr int kMaxCoverageK = 10;
constexpr double kValidCost = 1.0;  ///< C_total < 1.0 is valid (cm)
constexpr double kModeEps = 0.03;   ///< DBSCAN eps for N_m (m)
constexpr int kModeMinPoints = 5;   ///< DBSCAN min points for N_m

/// One ranked prediction, as scored by EvaluateCost.
struct RankedCost {
  double cost = 0;         ///< C_total (cm)
  bool violation = false;  ///< some phi_e < -m_e
};

/// What one method produced for one scene, already scored.
struct SceneInput {
  Strategy strategy = Strategy::kDirect;          ///< the episode's strategy
  bool missing = false;                           ///< no prediction at all for this scene
  std::vector<RankedCost> top_k;                  ///< best first
  std::vector<Eigen::Vector3d> candidate_tips_B;  ///< m, bin frame
  std::vector<bool> candidate_valid;              ///< same length as candidate_tips_B
  std::optional<bool> replay_top1;       ///< physics replay of the top-1 succeeded (if replayed)
  std::optional<bool> replay_best_of_5;  ///< some of the top 5 succeeded in replay (if replayed)
};

/// One scene's metrics.
struct SceneMetrics {
  Strategy strategy = Strategy::kDirect;
  bool has_prediction = false;  ///< top_k non-empty and not missing
  bool missing = false;
  double top1_cost = 0;         ///< cm; meaningful when has_prediction
  bool top1_violation = false;  ///< true for a scene without prediction
  int first_valid_rank = 0;     ///< 1-based rank of the first valid top-K entry; 0 = none
  int num_candidates = 0;
  double sigma_tip_cm = 0;    ///< 0 with fewer than 2 candidates
  int modes = 0;              ///< N_m
  double valid_fraction = 0;  ///< of the candidates; 0 without candidates
  std::optional<bool> replay_top1, replay_best_of_5;

  bool covered(int k) const { return first_valid_rank >= 1 && first_valid_rank <= k; }
};

/// Reduces one scene. Asserts candidate_tips_B and candidate_valid have equal length.
SceneMetrics ComputeSceneMetrics(const SceneInput& input);

/// Aggregate over a group of scenes. Fractions and means are NaN over an empty set.
struct MetricsSummary {
  int scenes = 0;
  int missing = 0;                          ///< scenes without prediction (counted as failures)
  int scored = 0;                           ///< scenes with a top-1 (C_avg is over these)
  double c_avg = 0;                         ///< cm
  int violations = 0;                       ///< scenes whose top-1 violates (missing ones included)
  double viol = 0;                          ///< violations / scenes
  std::array<double, kMaxCoverageK> cov{};  ///< cov[k-1] = Cov_k
  int multimodal_scenes = 0;  ///< scenes with >= 1 candidate (sigma, N_m, Cov are over these)
  double sigma_tip_cm = 0, modes = 0, valid_fraction = 0;
  int replay_scenes = 0;  ///< scenes with a replay verdict
  double replay_top1 = 0, replay_best_of_5 = 0;

  double cov_k(int k) const { return cov.at(k - 1); }
};

/// Per strategy (index = static_cast<int>(Strategy)) and all scenes together.
struct MetricsTable {
  std::array<MetricsSummary, kNumStrategies> by_strategy;
  MetricsSummary overall;
};

/// Aggregates scenes (in any order; the result does not depend on it beyond
/// floating-point summation order, which is the given order).
MetricsSummary Summarize(const std::vector<SceneMetrics>& scenes);
MetricsTable Tabulate(const std::vector<SceneMetrics>& scenes);

/// Mean pairwise Euclidean distance of the points, in the points' unit; 0 for < 2.
double MeanPairwiseDistance(const std::vector<Eigen::Vector3d>& points);

}  // namespace stowsim::validator
