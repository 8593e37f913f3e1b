#pragma once
/// @file The scene mesh M_all from one RGB-D view (paper §3.1 "3D Bin
/// Reconstruction"): wall grids, the lip, and one closed mesh per visible object.
///
/// Everything is in the bin frame B (DESIGN.md §3), metres. Works from the
/// Observation alone (depth, mask, camera, nominal pod), never from the
/// simulator's true meshes.

#include <array>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/pod_geometry.h"
#include "perception/observation.h"
#include "perception/tsdf.h"

namespace stowsim::perception {

struct Reconstruction {
  /// Wall surfaces in WallFace order, each an n x n grid whose triangles face
  /// into the bin (as PodGeometry::NominalWall).
  std::array<TriangleMesh, kNumWallFaces> walls;
  TriangleMesh lip;  ///< the lip band, a closed box (PodGeometry::LipMesh)
  /// One closed, outward-wound mesh per reconstructed object ...
  std::vector<TriangleMesh> objects;
  /// ... and its instance-mask id (>= kFirstItemId), same order.
  std::vector<int> object_ids;
};

struct ReconstructOptions {
  double voxel = 0.004;       ///< per-object TSDF grid spacing (m)
  double truncation = 0.012;  ///< TSDF truncation (m)
  int wall_nodes = 13;        ///< nodes along each side of a fitted wall grid
  // Completion by carving (perception/tsdf.h, TsdfOptions has the details).
  double max_depth_extent = 0.30;   ///< m behind the observed surface, at most
  double front_extent = 0.05;       ///< m behind near-vertical faces of objects with no top seen
  double top_fraction = 0.03;       ///< fraction of upward points for "top seen"
  double dense_coverage_lo = 0.72;  ///< clutter where ray completion starts ...
  double dense_coverage_hi = 0.85;  ///< ... and reaches max_depth_extent
  double lateral_margin = 0.0;      ///< m the ray completion may reach beside an object's y range
  int fill_passes = 3;              ///< 3x3 passes filling depth dropouts from same-id pixels
  int min_object_pixels = 30;       ///< objects with fewer points are skipped

  /// The fusion part of these options.
  TsdfOptions Fusion() const;
};

/// Reconstructs the scene of `observation`: BackProject() the view, fit the
/// walls to their points (FitWalls, perception/wall_fit.h), then for each object
/// id of the mask with at least min_object_pixels points fuse a TSDF from the
/// view, complete it by carving within the fitted wall bounds
/// (perception/tsdf.h) and mesh it by marching cubes; an object whose grid holds
/// no inside sample is dropped. Throws InputError (source "observation") when
/// CheckObservation() finds a violation.
Reconstruction Reconstruct(const Observation& observation, const ReconstructOptions& options = {});

/// Every field of `options` in one line, "voxel 0.004 m, truncation 0.012 m,
/// ...": what a trained model records of the perception that made its
/// training voxels (model/checkpoint.h, TrainingData::perception).
std::string DescribeOptions(const ReconstructOptions& options);

}  // namespace stowsim::perception
