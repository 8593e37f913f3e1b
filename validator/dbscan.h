#pragma once
/// @file DBSCAN clustering of 3-D points (Ester et al. 1996), with a uniform
/// grid of cell size eps for the neighbour queries.

#include <vector>

#include <Eigen/Core>

namespace stowsim::validator {

/// Cluster label per point: 0, 1, ... for clusters in order of discovery
/// (points visited in input order), -1 for noise. A point is a core point when
/// at least `min_points` points (itself included) lie within distance `eps`;
/// border points join the first cluster that reaches them. Deterministic.
///
/// "Within eps" means within eps + kDbscanSlack: points on a lattice whose
/// spacing divides eps (affordance tips lie on a 1 cm grid, eps is 3 cm) have
/// neighbours at exactly eps, and rounding must not decide whether they join.
/// The labels do not change under jitter of the points or of eps far below
/// the slack.
constexpr double kDbscanSlack = 1e-6;  ///< m (the points' unit)

std::vector<int> Dbscan(const std::vector<Eigen::Vector3d>& points, double eps, int min_points);

/// Number of clusters in a label vector (max label + 1).
int CountClusters(const std::vector<int>& labels);

}  // namespace stowsim::validator
