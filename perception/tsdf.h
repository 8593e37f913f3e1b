#pragma once
/// @file Single-view per-object TSDF fusion with completion by carving (paper
/// §3.1 "3D Bin Reconstruction").
///
/// For each object id of the instance mask a small grid covering the object's
/// back-projected points (plus a margin, down to the floor) is filled with a
/// truncated signed distance to the observed surface, then completed: the
/// unobserved rest of the object (its back, its underside) is every voxel that
/// the view does not show as free space, that lies inside the wall bounds and
/// under the object's observed top (the object's footprint, seen from above,
/// filled down to the floor). MarchingCubes() turns the grid into a closed mesh.
///
/// Frames: camera C (core/camera.h), bin frame B (DESIGN.md §3). Grids are in B.
/// Values: negative inside, positive outside, in [-1, 1] (units of the truncation).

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
  /// Completion never reaches further than this behind the observed surface
  /// along the camera ray (m).
  double max_depth_extent = 0.15;
  /// Dropout pixels (depth 0) take the mean depth of same-id neighbours, this
  /// many 3x3 passes; pixels still empty afterwards are "unknown".
  int fill_passes = 3;
  /// Objects with fewer back-projected points are not reconstructed.
  int min_object_pixels = 30;
};

/// One observation prepared for fusion: dropout-filled depth, per-object point
/// bounds and footprints, and the wall bounds. Build once, then Fuse() each object.
class ObjectFusion {
 public:
  /// `cloud` is BackProject(observation) (object points give each object's
  /// bounds and footprint); `walls` bound the interior (fitted or nominal n x n
  /// grids facing into the bin, WallFace order). The observation is assumed
  /// valid (ValidateObservation).
  ObjectFusion(const Observation& observation, const PointCloud& cloud,
               const std::array<TriangleMesh, kNumWallFaces>& walls, const TsdfOptions& options);
  ~ObjectFusion();
  ObjectFusion(const ObjectFusion&) = delete;
  ObjectFusion& operator=(const ObjectFusion&) = delete;

  /// The object ids (>= kFirstItemId) with at least min_object_pixels valid
  /// pixels, ascending.
  const std::vector<int>& object_ids() const;
  /// The fused and completed grid of object `id` (one of object_ids()).
  ScalarGrid Fuse(int id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stowsim::perception
