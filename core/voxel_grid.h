#pragma once
/// @file The voxel grid of DESIGN.md §3: 32^3 cells over x in [0, 0.30],
/// y in [-0.15, 0.15], z in [0, 0.30] of the bin frame B (9.375 mm cells).
///
/// Memory layout, used by every module: index [x][y][z] in C order, i.e.
/// flat index (ix * 32 + iy) * 32 + iz. A channel is 32^3 = 32768 values; the
/// 6-channel tensor is [channel][x][y][z] in that order, channels
/// [O_occupy, O_object, O_blade, M_occupy, M_object, M_blade].

#include <sstream>
#include <string>

#include <Eigen/Core>

namespace stowsim {

constexpr int kVoxels = 32;
constexpr int kVoxelCount = kVoxels * kVoxels * kVoxels;
constexpr double kVoxelSize = 0.30 / kVoxels;
constexpr int kTensorChannels = 6;
enum VoxelChannel {
  kOccupy = 0,
  kObject = 1,
  kBlade = 2,
  kMaskOccupy = 3,
  kMaskObject = 4,
  kMaskBlade = 5
};

/// The grid's lower corner in B.
inline Eigen::Vector3d VoxelGridOrigin() { return Eigen::Vector3d(0.0, -0.15, 0.0); }

inline int VoxelIndex(int ix, int iy, int iz) { return (ix * kVoxels + iy) * kVoxels + iz; }

/// Centre of voxel (ix, iy, iz) in B.
inline Eigen::Vector3d VoxelCenter(int ix, int iy, int iz) {
  return VoxelGridOrigin() + kVoxelSize * Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5);
}

/// Lower and upper corners of voxel (ix, iy, iz) in B.
inline Eigen::Vector3d VoxelLower(int ix, int iy, int iz) {
  return VoxelGridOrigin() + kVoxelSize * Eigen::Vector3d(ix, iy, iz);
}
inline Eigen::Vector3d VoxelUpper(int ix, int iy, int iz) {
  return VoxelLower(ix + 1, iy + 1, iz + 1);
}

/// Mirror in y (the paper's horizontal-flip augmentation): voxel iy <-> 31 - iy.
inline int MirrorY(int iy) { return kVoxels - 1 - iy; }

/// The grid in one line, "32^3 cells of 0.009375 m from (0, -0.15, 0) m in B,
/// [x][y][z] C order": what a trained model records (model/checkpoint.h), so
/// that a model of another grid is refused rather than misread.
inline std::string VoxelGridDescriptor() {
  std::ostringstream out;
  const Eigen::Vector3d o = VoxelGridOrigin();
  out << kVoxels << "^3 cells of " << kVoxelSize << " m from (" << o.x() << ", " << o.y() << ", "
      << o.z() << ") m in B, [x][y][z] C order";
  return out.str();
}

/// The tensor's channels in VoxelChannel order, comma-separated.
inline std::string VoxelChannelsDescriptor() {
  return "O_occupy,O_object,O_blade,M_occupy,M_object,M_blade";
}

}  // namespace stowsim
