#pragma once
/// @file Test support: metric geometries of the static cost tests, a pod with
/// flat nominal walls and its lip, optionally with axis-aligned boxes.

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/pod_geometry.h"
#include "tests/testing/nominal_pod.h"
#include "tests/validator/testing/meshes.h"
#include "validator/static_cost.h"

namespace stowsim::validator::testing {

/// Flat nominal walls (13 x 13 nodes, the grid perception fits; the families'
/// true walls have 7) and the lip of `pod`, no items.
inline CostGeometry EmptyPod(const PodGeometry& pod) {
  CostGeometry g;
  for (int f = 0; f < kNumWallFaces; ++f) {
    g.walls[f] = pod.NominalWall(static_cast<WallFace>(f), 13);
  }
  g.lip = pod.LipMesh();
  g.width = pod.width;
  g.height = pod.height;
  g.depth = pod.depth;
  return g;
}

/// EmptyPod(NominalPod()) plus axis-aligned boxes (centre, size), in B.
inline CostGeometry PodWithBoxes(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes) {
  CostGeometry g = EmptyPod(stowsim::testing::NominalPod());
  for (const auto& [centre, size] : boxes) {
    Box box;
    box.size = size;
    box.X_BS = Pose(Eigen::Matrix3d::Identity(), centre);
    g.items.push_back(box.Mesh());
  }
  return g;
}

}  // namespace stowsim::validator::testing
