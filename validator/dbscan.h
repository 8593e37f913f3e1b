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
std::vector<int> Dbscan(const std::vector<Eigen::Vector3d>& points, double eps, int min_points);

/// Number of clusters in a label vector (max label + 1).
int CountClusters(const std::vector<int>& labels);

}  // namespace stowsim::validator
