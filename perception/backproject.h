#pragma once
/// @file Depth image to a labelled point cloud in the bin frame.
///
/// Frames: camera C in OpenCV convention (core/camera.h), bin frame B
/// (DESIGN.md §3). Every pixel (u, v) with a finite depth z > 0 becomes
/// p_C = z K^-1 [u v 1]^T and p_B = X_BC p_C, in metres.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "perception/observation.h"

namespace stowsim::perception {

/// One back-projected view. All vectors have one entry per point, in
/// row-major pixel order.
struct PointCloud {
  std::vector<Eigen::Vector3d> p_B;  ///< points in B (m)
  /// Unit surface normals in B from depth neighbours (central differences),
  /// oriented toward the camera; zero where they are unknown (a neighbour has
  /// no return, carries another mask id or lies across a depth jump).
  std::vector<Eigen::Vector3d> n_B;
  std::vector<uint8_t> id;  ///< mask id of the point's pixel
  std::vector<int> pixel;   ///< v * width + u

  size_t size() const { return p_B.size(); }
};

/// Back-projects every pixel of `observation` with a finite depth > 0.
/// Normals come from central differences of the back-projected neighbours two
/// pixels away (one pixel where those are unusable), which averages some of the
/// depth noise. Throws InputError (source "observation") when
/// CheckObservation() finds a violation.
PointCloud BackProject(const Observation& observation);

}  // namespace stowsim::perception
