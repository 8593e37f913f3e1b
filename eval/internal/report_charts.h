#pragma once
/// @file The report's inline SVG charts: Cov_K curves and metrics against
/// clutter (GCU bins of 10 %).

#include <string>
#include <vector>

#include "eval/evaluation.h"

namespace stowsim::eval::internal {

/// One line of a chart.
struct Series {
  std::string name;
  std::vector<double> y;  ///< NaN: no point
};

/// An SVG line chart with x at categorical positions, y clamped to [y_min, y_max].
std::string LineChart(const std::string& title, const std::vector<std::string>& x_labels,
                      const std::string& x_name, const std::string& y_name,
                      const std::vector<Series>& series, double y_min, double y_max);

/// Cov_K for K = 1 .. kMaxCoverageK, one line per method (up to its K).
std::string CovKChart(const Evaluation& e, int split, CostAgainst against);

/// GCU bins of 10 %: the scenes of `split` per bin.
std::vector<std::vector<int>> GcuBins(const Evaluation& e, int split);

/// Per GCU bin: the mean top-1 C_total (`cost`) or Cov_5 of each method.
std::string ClutterChart(const Evaluation& e, int split, CostAgainst against, bool cost);

}  // namespace stowsim::eval::internal
