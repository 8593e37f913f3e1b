#pragma once
/// @file The blade as a replay simulates it (validator/replay.h): one
/// full-length plate box that slides along the blade's x axis as the extension
/// changes, and the points on its faces that meet the fabric walls.
///
/// Frames: B the bin frame; P a placement's blade root frame (X_BP); S the
/// plate body's frame, at the centre of the full-length plate box with axes
/// parallel to P's (Bullet's body frame of the blade). With plate length L and
/// extension b, S sits at x = b - L/2 in P, so the tip T is at x = L/2 in S.
/// SI units.

#include <vector>

#include <Eigen/Geometry>

#include "core/blade.h"

namespace stowsim::validator::internal {

/// X_BS: the plate body's pose for `placement`, the plate `length` long (m).
Eigen::Isometry3d PlateBodyPose(const BladePlacement& placement, double length);

/// The placement with extension `extension` whose plate body is at X_BS: the
/// inverse of PlateBodyPose.
BladePlacement PlacementFromPlateBody(const Eigen::Isometry3d& X_BS, double extension,
                                      double length);

/// p_ST: the tip T of a plate `length` long, in S.
inline Eigen::Vector3d PlateTipInS(double length) { return Eigen::Vector3d(length / 2, 0, 0); }

/// Points on both faces (y = -t/2 and y = +t/2) of the full-length plate along
/// its top edge, centre line and bottom edge, at most 1 cm apart along x, in S.
std::vector<Eigen::Vector3d> PlateSamplesInS(const BladeSpec& blade);

}  // namespace stowsim::validator::internal
