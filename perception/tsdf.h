#pragma once
/// @file Single-view per-object TSDF fusion with completion by carving (paper
/// §3.1 "3D Bin Reconstruction").
///
/// For each object id of the instance mask a small grid covering the object's
/// back-projected points (plus a margin, down to the floor, and back along the
/// camera rays as far as completion may reach) holds a truncated signed distance
/// to the observed surface. Unobserved surfaces (backs, undersides) are then
/// completed by carving: a sample is inside the object when
///  - it lies behind an observed surface along its camera ray (no depth pixel
///    shows it as free space), and
///  - it lies inside the wall bounds (not beyond a wall surface, not below the
///    floor), and
///  - it lies in the object's completion region: under the object's footprint
///    seen from above (the convex hull of its points' columns, each filled from
///    the floor up to the object's observed top), or within `front_extent`
///    behind a near-vertical surface of an object whose top is not seen, or,
///    in a densely packed view, within the clutter-dependent ray extent behind
///    any surface of the object (see TsdfOptions).
/// MarchingCubes() turns the grid into a closed mesh.
///
/// Frames: camera C (core/camera.h), bin frame B (DESIGN.md §3). Grids are in B.
/// Values: negative inside, positive outside, in [-1, 1] (units of the truncation).
///
/// Tested through perception::Reconstruct in tests/perception/reconstruct_test.cc.

#include <array>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "core/pod_geometry.h"
#include "perception/backproject.h"
#include "perception/marching_cubes.h"
#include "perception/observation.h"

namespace stowsim::perception {

struct TsdfOptions {
  double voxel = 0.004;       ///< grid spacing (m)
  double truncation = 0.012;  ///< TSDF truncation (m): the observed surface's band
  /// Completion never reaches further than this behind the observed surface,
  /// measured as depth along the optical axis (m).
  double max_depth_extent = 0.30;
  /// How far a near-vertical surface (|n_z| < 0.5) of an object whose top is not
  /// seen is extended away from the camera (m).
  double front_extent = 0.05;
  /// An object's top counts as seen when at least this fraction of its points
  /// have an upward normal (n_z > 0.7).
  double top_fraction = 0.03;
  /// Clutter: the fraction of the view's object, floor and back-wall pixels
  /// that are object pixels. From dense_coverage_lo to dense_coverage_hi the
  /// completion behind every object surface grows linearly from 0 to
  /// max_depth_extent: in a densely packed bin, occluded space is mostly items.
  double dense_coverage_lo = 0.72;
  double dense_coverage_hi = 0.85;
  /// The ray and front completion (not the footprint) stays within the
  /// object's observed lateral extent (its points' y range in B) widened by
  /// this much on each side (m; infinity: unbounded). A surface seen at an
  /// angle hides the space beside the object as well as behind it, and in a
  /// packed pod that space is often the gap a blade goes into: a ray swept on
  /// behind a front item would fill the free corner against the side wall.
  double lateral_margin = 0.0;
  /// Dropout pixels (depth 0) take the mean depth of same-id neighbours, this
  /// many 3x3 passes; pixels still empty afterwards are "unknown".
  int fill_passes = 3;
  /// Objects with fewer back-projected points are not reconstructed.
  int min_object_pixels = 30;
};

/// One observation prepared for fusion: dropout-filled depth, per-object points,
/// the wall bounds and the view's clutter. Build once, then Fuse() each object.
class ObjectFusion {
 public:
  /// `cloud` is BackProject(observation) (object points give each object's
  /// bounds and footprint, normals tell top and near-vertical surfaces); `walls`
  /// bound the interior (fitted or nominal n x n grids facing into the bin,
  /// WallFace order). The observation must be valid (CheckObservation).
  ObjectFusion(const Observation& observation, const PointCloud& cloud,
               const std::array<TriangleMesh, kNumWallFaces>& walls, const TsdfOptions& options);
  ~ObjectFusion();
  ObjectFusion(const ObjectFusion&) = delete;
  ObjectFusion& operator=(const ObjectFusion&) = delete;

  /// The object ids (>= kFirstItemId) with at least min_object_pixels points, ascending.
  const std::vector<int>& object_ids() const;
  /// The view's clutter (see TsdfOptions::dense_coverage_lo), in [0, 1].
  double coverage() const;
  /// The fused and completed grid of object `id`; an empty grid for an id that
  /// is not in object_ids().
  ScalarGrid Fuse(int id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stowsim::perception
