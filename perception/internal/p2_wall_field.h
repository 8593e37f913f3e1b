#pragma once
/// @file A wall surface as a height field over its nominal plane, for fast
/// "beyond the wall" tests (voxelization and carving).
///
/// A wall is an open n x n grid whose triangles face into the bin
/// (core/pod_geometry.h NominalWall, sim's settled walls, FitWalls). Its normal
/// axis and outward direction are read from the winding (the mean triangle
/// normal points into the bin), not from its slot, so a mirrored wall still
/// works. The surface is resampled on a regular lattice over the two
/// tangential axes; queries are bilinear and clamp to the lattice edges (the
/// wall is extended flat beyond its rim).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/pod_geometry.h"

namespace stowsim::perception::internal {

class WallField {
 public:
  WallField() = default;
  /// Resamples `wall` with about `lattice` samples along each tangential axis.
  /// A wall with no triangles gives an empty field (nothing is beyond it).
  explicit WallField(const TriangleMesh& wall, int lattice = 64);

  bool empty() const { return heights_.empty(); }
  /// The normal axis (0 x, 1 y, 2 z) and the outward sign (+1 or -1) along it.
  int axis() const { return axis_; }
  int outward() const { return outward_; }
  int u_axis() const { return (axis_ + 1) % 3; }
  int v_axis() const { return (axis_ + 2) % 3; }
  /// The surface's coordinate along axis() at tangential position (u, v).
  double Height(double u, double v) const;
  /// Whether p_B is strictly beyond the surface (outside the bin).
  bool Beyond(const Eigen::Vector3d& p_B) const {
    if (empty()) return false;
    const double h = Height(p_B[u_axis()], p_B[v_axis()]);
    return outward_ * (p_B[axis_] - h) > 0;
  }
  /// The innermost and outermost surface coordinate along axis().
  double inner() const { return inner_; }
  double outer() const { return outer_; }

 private:
  int axis_ = 0, outward_ = 1;
  int nu_ = 0, nv_ = 0;
  double u0_ = 0, v0_ = 0, du_ = 1, dv_ = 1;
  double inner_ = 0, outer_ = 0;
  std::vector<double> heights_;  ///< [iu][iv]
};

/// The five wall fields of a bin.
using WallFields = std::array<WallField, kNumWallFaces>;
WallFields MakeWallFields(const std::array<TriangleMesh, kNumWallFaces>& walls);

}  // namespace stowsim::perception::internal
