#pragma once
/// @file A mesh's signed distance sampled on a regular grid, exact where sampling is not.
///
/// Nodes every `spacing` metres over an axis-aligned region of B hold the exact
/// signed distance (MeshDistance) and its gradient. At query time a cell is
/// answered by trilinear interpolation of its eight nodes when that is known to
/// be accurate, and by an exact MeshDistance query (warm-started from the
/// triangle closest to the cell's first corner) otherwise. A cell is interpolated when
///
///   (1) its corners agree with one smooth function: the estimated trilinear
///       error (h/4) * sum_axis max_edge |delta g_axis| <= kInterpolationTolerance,
///       where g is the SDF gradient at the corners and the max runs over the
///       four cell edges along each axis. (h/4)|delta f'| bounds the 1-D linear
///       interpolation error of any function with monotone derivative, kinks
///       (medial surfaces) included, and trilinear interpolation errs by at
///       most the sum of its three 1-D errors; and
///   (2) every cell edge passes the trapezoid check
///       |f_j - f_i - (g_i + g_j)/2 . (x_j - x_i)| <= kInterpolationTolerance,
///       which catches steps between parallel faces that (1) cannot see; or
///   (3) the whole cell lies beyond the band (|f| >= band + half a cell
///       diagonal at every corner): there only the sign and a lower bound on
///       |f| matter, and the Lipschitz bound gives both.
///
/// Everything else (cells the surface crosses near an edge or vertex, cells on
/// a medial surface, curved surfaces, small features) is exact. The residual
/// assumption is that no surface feature fits between a cell's corners without
/// changing their gradients (a spike or slit thinner than a cell); items are
/// centimetres thick and cells a few millimetres.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "validator/internal/mesh_distance.h"

namespace stowsim::validator::internal {

/// Estimated trilinear error (m) above which a cell is evaluated exactly.
/// The estimate is taken over the cell's edges, not its interior lines, so it
/// is a bound only up to that sampling; 0.2 mm leaves a factor of five to the
/// 1 mm contract, and the largest error measured is 0.17 mm (element_field.h).
constexpr double kInterpolationTolerance = 2e-4;
/// What ValueOrBound's corner bound gives away for the nodes' float storage (m).
constexpr double kBoundSlack = 1e-6;

class SampledSdf {
 public:
  SampledSdf() = default;
  /// Samples `mesh` over `region` (grown to whole cells) every `spacing` metres.
  /// `band`: beyond |SDF| >= band only a lower bound is needed (see file comment).
  SampledSdf(const TriangleMesh& mesh, SignMode mode, const Eigen::AlignedBox3d& region,
             double spacing, double band);

  /// Whether p lies in the sampled region (then Value() may be called).
  bool Contains(const Eigen::Vector3d& p) const {
    return !empty_ && (p.array() >= lo_.array()).all() && (p.array() <= hi_.array()).all();
  }
  /// Signed distance (m) at p, which must satisfy Contains(p).
  double Value(const Eigen::Vector3d& p) const;
  /// Value(p), or, in an exact cell where the corners' exact distances bound
  /// the SDF at p from below by at least `threshold`, that lower bound (which
  /// spares the exact query). A result below `threshold` is Value(p) itself.
  double ValueOrBound(const Eigen::Vector3d& p, double threshold) const;

  bool empty() const { return empty_; }
  const MeshDistance& mesh() const { return mesh_; }
  double spacing() const { return h_; }
  int num_nodes() const { return static_cast<int>(value_.size()); }
  int num_cells() const { return static_cast<int>(exact_.size()); }
  int num_exact_cells() const { return exact_count_; }

 private:
  int Node(int i, int j, int k) const { return i + nx_ * (j + ny_ * k); }

  MeshDistance mesh_;
  bool empty_ = true;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();
  double h_ = 0, inv_h_ = 0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> value_;    // per node, x fastest
  std::vector<int32_t> hint_;   // per node: its closest triangle
  std::vector<uint8_t> exact_;  // per cell: 1 = evaluate exactly
  int exact_count_ = 0;
};

inline double SampledSdf::Value(const Eigen::Vector3d& p) const {
  return ValueOrBound(p, std::numeric_limits<double>::infinity());
}

inline double SampledSdf::ValueOrBound(const Eigen::Vector3d& p, double threshold) const {
  const Eigen::Vector3d u = (p - lo_) * inv_h_;
  const int i = std::min(static_cast<int>(u.x()), nx_ - 2);
  const int j = std::min(static_cast<int>(u.y()), ny_ - 2);
  const int k = std::min(static_cast<int>(u.z()), nz_ - 2);
  const int n = Node(i, j, k);
  const double fx = u.x() - i, fy = u.y() - j, fz = u.z() - k;
  const int sy = nx_, sz = nx_ * ny_;
  const float* v = value_.data() + n;
  if (exact_[i + (nx_ - 1) * (j + (ny_ - 1) * k)]) {
    if (threshold < std::numeric_limits<double>::infinity()) {
      // The exact SDF is 1-Lipschitz and exact at the nodes: SDF(p) >= v_c - |p - x_c|.
      double bound = -std::numeric_limits<double>::infinity();
      for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = c >> 2;
        const double ex = fx - di, ey = fy - dj, ez = fz - dk;
        bound = std::max(bound, v[di + sy * dj + sz * dk] -
                                    h_ * std::sqrt(ex * ex + ey * ey + ez * ez) - kBoundSlack);
      }
      if (bound >= threshold) return bound;
    }
    return mesh_.SignedDistance(p, hint_[n]);
  }
  const double c00 = v[0] + fx * (v[1] - v[0]);
  const double c10 = v[sy] + fx * (v[sy + 1] - v[sy]);
  const double c01 = v[sz] + fx * (v[sz + 1] - v[sz]);
  const double c11 = v[sz + sy] + fx * (v[sz + sy + 1] - v[sz + sy]);
  const double c0 = c00 + fy * (c10 - c00);
  const double c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

}  // namespace stowsim::validator::internal
