#pragma once
/// @file Geometry types used across modules.
///
/// Frames follow DESIGN.md §3: bin frame B (x into the bin, y left as seen from
/// the camera, z up, origin at the centre of the bottom edge of the opening).
/// Units are SI (metres). A pose on disk is [x, y, z, qw, qx, qy, qz].

#include <array>
#include <vector>

#include <Eigen/Geometry>

namespace stowsim {

/// An indexed triangle mesh. Triangles wind counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;

  /// Axis-aligned bounds of the vertices; (+inf, -inf) for an empty mesh.
  Eigen::AlignedBox3d Bounds() const;
  /// Enclosed volume by the divergence theorem (m^3); meaningful for closed meshes.
  double Volume() const;
  /// This mesh with every vertex mapped through X (X_AB applied to p_B gives p_A).
  TriangleMesh Transformed(const Eigen::Isometry3d& X) const;
  /// This mesh with every vertex multiplied component-wise by `scale`.
  TriangleMesh Scaled(const Eigen::Vector3d& scale) const;
  /// Appends `other` (indices shifted).
  void Append(const TriangleMesh& other);
};

/// A closed axis-aligned box [lo, hi] with outward-facing triangles.
TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// [x, y, z, qw, qx, qy, qz] for a pose, quaternion normalised with qw >= 0.
std::array<double, 7> PoseToArray(const Eigen::Isometry3d& X);
/// Inverse of PoseToArray; the quaternion is normalised.
Eigen::Isometry3d PoseFromArray(const std::array<double, 7>& a);

/// A camera-style pose looking from `eye` at `target` with the given up hint,
/// in OpenCV camera convention (camera x right, y down, z forward). Returns X_BC.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up);

}  // namespace stowsim
