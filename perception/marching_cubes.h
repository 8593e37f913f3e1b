#pragma once
/// @file Marching cubes: a closed, consistently oriented iso-surface mesh of a
/// scalar field sampled on a regular grid.
///
/// Sign convention: a sample is inside when its value is below the iso level
/// (a signed distance that is negative inside). Samples outside the grid count
/// as outside, as if the grid were padded by one layer of +infinity, so the
/// output is always watertight: every edge is shared by exactly two triangles,
/// which wind counter-clockwise seen from outside (core/geometry.h).
///
/// Tested in tests/perception/reconstruct_test.cc (MarchingCubesTest).

#include <vector>

#include <Eigen/Core>

#include "core/geometry.h"

namespace stowsim::perception {

/// A scalar field on a regular grid in the bin frame B. Sample (i, j, k) lies at
/// origin + spacing * (i, j, k) (m) and is stored at values[(i * size.y() + j) * size.z() + k]
/// (C order [x][y][z], as core/voxel_grid.h).
struct ScalarGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double spacing = 0.004;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  std::vector<float> values;

  /// Allocates size.prod() samples, all set to `fill`.
  void Reset(const Eigen::Vector3d& grid_origin, double grid_spacing,
             const Eigen::Vector3i& grid_size, float fill);
  int Index(int i, int j, int k) const { return (i * size.y() + j) * size.z() + k; }
  float At(int i, int j, int k) const { return values[Index(i, j, k)]; }
  Eigen::Vector3d Position(int i, int j, int k) const {
    return origin + spacing * Eigen::Vector3d(i, j, k);
  }
};

/// The surface {f = iso} of `grid`, inside where f < iso. Vertices lie on grid
/// edges (linear interpolation, kept a hair away from the samples so no
/// triangle degenerates to a point) and are shared between neighbouring cubes;
/// a cube whose surface loop has no fan free of chords across an ambiguous face
/// adds one vertex at the loop's centroid (internal/p2_mc_tables.h). Ambiguous
/// faces separate the inside samples. An empty or all-outside grid gives an
/// empty mesh.
TriangleMesh MarchingCubes(const ScalarGrid& grid, float iso = 0.0f);

/// Whether every undirected edge of `mesh` is used by exactly two triangles, once
/// in each direction (closed and consistently oriented). False for a mesh
/// without triangles or with a degenerate (repeated-index) triangle.
bool IsClosedOriented(const TriangleMesh& mesh);

}  // namespace stowsim::perception
