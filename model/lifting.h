#pragma once
/// @file The geometric lifting of VV Distill (paper §3.4 "RGB Distillation"):
/// which patch of the field-of-view crop each cell of the voxel box is seen
/// through, from the camera's position alone.
///
/// Frames: bin frame B (DESIGN.md §3), metres. The crop
/// (perception/field_of_view.h) rectifies the voxel box's front face x = 0:
/// crop pixel (c, r) of a size S crop shows the camera ray through
/// p_B = (0, 0.15 - 0.30 (c + 0.5) / S, 0.30 - 0.30 (r + 0.5) / S). That ray
/// goes on into the box, so every point q behind the face lies on the ray of
/// exactly one crop point: where the line from the camera centre o_B through q
/// meets x = 0. The student's kPatchGrid x kPatchGrid tokens each cover a square
/// of (S / kPatchGrid)² crop pixels; a cell of the kLiftGrid³ lifting volume
/// takes the token of the patch whose rays pass through its centre. This uses
/// K and X_BC only through o_B (the homography of the crop already holds K):
/// mirroring o_B in y mirrors the lifting exactly (column c <-> kPatchGrid - 1
/// - c, iy <-> kLiftGrid - 1 - iy).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace stowsim::model {

/// Patch tokens per side of the crop (each 8 x 8 pixels of the 128² crop).
constexpr int kPatchGrid = 16;
constexpr int kPatchCount = kPatchGrid * kPatchGrid;
/// Cells per side of the lifting volume over the voxel box (two voxels each).
constexpr int kLiftGrid = 16;
constexpr int kLiftCells = kLiftGrid * kLiftGrid * kLiftGrid;
/// Geometry features per lifting cell (LiftVoxelBox).
constexpr int kLiftFeatures = 16;

/// Cell (ix, iy, iz) of the lifting volume, flat index (ix * 16 + iy) * 16 + iz
/// like core/voxel_grid.h; its centre in B is the centre of voxels 2i..2i+1.
inline int LiftIndex(int ix, int iy, int iz) { return (ix * kLiftGrid + iy) * kLiftGrid + iz; }
Eigen::Vector3d LiftCellCenter(int ix, int iy, int iz);

/// The patch (row * kPatchGrid + column) whose crop pixels' rays contain the
/// point q_B behind the front face, for a camera centred at o_B; kPatchCount
/// when the ray meets x = 0 outside the face. `crop_uv`, when given, receives
/// the meeting point in patch units (column, row in [0, kPatchGrid) inside).
/// Throws std::invalid_argument unless o_B.x() < 0 <= q_B.x() (the camera in
/// front of the face) and both are finite.
int PatchOfPoint(const Eigen::Vector3d& o_B, const Eigen::Vector3d& q_B,
                 Eigen::Vector2d* crop_uv = nullptr);

/// The lifting of one episode's camera.
struct Lifting {
  /// kLiftCells patch indices (LiftIndex order): PatchOfPoint of each cell
  /// centre, kPatchCount = outside the crop.
  std::vector<int64_t> patch;
  /// [kLiftFeatures][kLiftCells], the positional encoding the student adds to
  /// the lifted tokens, all from the geometry: d = the distance from the face
  /// to the cell centre along its ray over 0.30 m; u, v = the offset of the ray
  /// inside its patch (column, row) in [-0.5, 0.5]; the cell centre x, y, z
  /// scaled to [-1, 1]; sin and cos of π d and 2π d, of π u and of π v; 1 for a
  /// cell outside the crop (else 0); and x' = cos(π x). Under the y mirror (o_B
  /// and the cells mirrored) y and u change sign and the rest is unchanged.
  std::vector<float> features;
};

/// Throws std::invalid_argument unless o_B is finite with x < 0.
Lifting LiftVoxelBox(const Eigen::Vector3d& o_B);

}  // namespace stowsim::model
