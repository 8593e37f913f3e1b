#pragma once
/// @file The signed-distance field of one cost element (a wall face or an item).
///
/// An element is the union of one or more solids (the bottom element is the
/// floor's beyond-side plus the lip box); its SDF is the minimum over the
/// solids', which is exact outside the union and, inside, a value between the
/// true SDF and zero. Every value is clamped to at most `band`: beyond the
/// band only a lower bound is promised (static_cost.h).
///
/// A closed solid (item, lip) is sampled over its bounding box grown by the
/// band and a cell; outside that box the SDF is >= band, so `band` is returned.
///
/// A wall is an open surface whose solid lies beyond it (opposite its triangle
/// normals). Beyond the surface's rim the wall continues as its edge plane:
/// the least-squares plane through its boundary loop (for the pod's walls the
/// nominal plane, on which the sewn edges stay), so neighbouring walls' planes
/// meet at the pod's box edges. The surface is extended by a skirt of
/// triangles in that plane, one metre wide, before sampling, so distances and
/// pseudonormal signs near the rim are those of the extended surface. Outside
/// the sampled box (the wall's bounds grown by the band and a cell) the value
/// is the signed distance to the edge plane, which is exact there whenever it
/// is below the band in magnitude (the surface itself is farther than the band).

#include <algorithm>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "core/geometry.h"
#include "validator/internal/sampled_sdf.h"

namespace stowsim::validator::internal {

// Resolution and error. Node spacing 8 mm for closed solids, 12 mm for walls
// (coarser for solids that would exceed kMaxNodesPerSolid nodes). Cells whose
// estimated trilinear error exceeds kInterpolationTolerance (0.2 mm) are
// answered exactly (sampled_sdf.h), so the error within the band is that
// estimate's: measured against exact references, at most 0.16 mm on boxes,
// 48- and 64-sided prisms and an L-shape in random poses, and 0.17 mm (walls)
// and 0.12 mm (items) over 20 settled default scenes, against the 1 mm that
// static_cost.h promises. About 40 % of an item's cells near its surface are
// exact; a default scene builds in about 60 ms on one core.

/// Grid spacing for closed solids (items, lip), m.
constexpr double kClosedSpacing = 0.008;
/// Grid spacing for walls, m. Their triangles are centimetres wide and nearly
/// coplanar, so most cells interpolate exactly and a coarser grid suffices.
constexpr double kWallSpacing = 0.012;
/// Largest number of nodes per solid; larger solids get a coarser grid.
constexpr double kMaxNodesPerSolid = 250000;

/// A wall extended by its skirt, and its edge plane n . p = offset (n into the bin).
struct ExtendedWall {
  TriangleMesh mesh;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
};

/// Builds the skirt described in the file comment. Throws std::invalid_argument
/// if the wall is not an oriented surface with exactly one boundary loop.
ExtendedWall ExtendWall(const TriangleMesh& wall, double skirt_width);

/// The SDF of one element: the minimum over its solids, clamped to `band`.
/// Built once, then queried from any number of threads (queries are const).
class ElementField {
 public:
  /// `closed_spacing`, `wall_spacing`: the grid spacings (m) of closed solids
  /// and walls (kClosedSpacing, kWallSpacing unless a caller trades exact
  /// cells, answered by mesh queries, for nodes).
  explicit ElementField(double band, double closed_spacing = kClosedSpacing,
                        double wall_spacing = kWallSpacing)
      : band_(band), closed_spacing_(closed_spacing), wall_spacing_(wall_spacing) {}

  /// Adds a closed solid (outward-wound mesh). An empty mesh adds nothing.
  void AddClosed(const TriangleMesh& mesh);
  /// Adds the solid beyond an open wall surface. An empty mesh adds nothing.
  void AddWall(const TriangleMesh& wall);

  /// SDF (m) at p_B, clamped to <= band.
  double Sdf(const Eigen::Vector3d& p_B) const;
  /// Sdf(p_B) where that is below `threshold`; otherwise some value in
  /// [threshold, Sdf(p_B)] (SampledSdf::ValueOrBound).
  double SdfOrBound(const Eigen::Vector3d& p_B, double threshold) const;

  /// Sampling statistics over the element's solids.
  int num_nodes() const;
  int num_exact_cells() const;
  int num_cells() const;

 private:
  struct Solid {
    SampledSdf sdf;
    bool wall = false;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double offset = 0;
  };
  double band_;
  double closed_spacing_;
  double wall_spacing_;
  std::vector<Solid> solids_;
};

inline double ElementField::Sdf(const Eigen::Vector3d& p_B) const {
  return SdfOrBound(p_B, std::numeric_limits<double>::infinity());
}

inline double ElementField::SdfOrBound(const Eigen::Vector3d& p_B, double threshold) const {
  double best = band_;
  for (const Solid& s : solids_) {
    double v;
    if (s.sdf.Contains(p_B)) {
      v = s.sdf.ValueOrBound(p_B, threshold);
    } else if (s.wall) {
      v = s.normal.dot(p_B) - s.offset;
    } else {
      continue;
    }
    best = std::min(best, v);
  }
  return best;
}

}  // namespace stowsim::validator::internal
