#pragma once
/// @file Blade placements as the vectors the flow-matching pose methods learn
/// (docs/baselines.md "Pose representation"), all in the bin frame B.
///
/// A placement (root pose X_BP, extension b) becomes kPoseDims = 10 numbers:
///   [0..2]  root translation, (t - c) / s with c = (0.15, 0, 0.15) m, the
///           centre of the voxel box (core/voxel_grid.h), and s = 0.15 m;
///   [3..8]  the first two columns of the rotation R_BP (the continuous 6D
///           representation of Zhou et al., CVPR 2019);
///   [9]     b / s - 1 (b in [0, 0.30] m maps to [-1, 1]).
/// Decoding orthonormalises the two columns (Gram-Schmidt, the third is their
/// cross product) and clamps b to [0, 0.30]. A degenerate rotation (a column
/// of norm below 1e-6, or two parallel columns) decodes to the identity.
///
/// Mirroring B in y (the y-flip augmentation, MirrorY of core/voxel_grid.h)
/// maps X_BP to M X_BP M with M = diag(1, -1, 1): still a rotation, and the
/// plate (symmetric about its own x-z plane) lands on the mirrored voxels.

#include <array>

#include <Eigen/Core>

#include "core/blade.h"

namespace stowsim::model {

constexpr int kPoseDims = 10;
using PoseVector = std::array<float, kPoseDims>;

PoseVector EncodePose(const BladePlacement& placement);
BladePlacement DecodePose(const float* v);

/// The placement mirrored in y of B: X_BP -> M X_BP M, b unchanged.
BladePlacement MirrorPlacementY(const BladePlacement& placement);

/// A point of B as the point-cloud method sees it: (p - c) / s as above.
Eigen::Vector3f NormalisePoint(const Eigen::Vector3f& p_B);

}  // namespace stowsim::model
