#pragma once
/// @file The occupancy channels and the 6-channel input tensor (DESIGN.md §5,
/// paper §3.1 "Multi-Channel Voxelization").
///
/// Every grid here is the 32^3 grid of core/voxel_grid.h over x in [0, 0.30],
/// y in [-0.15, 0.15], z in [0, 0.30] of the bin frame B: one byte (0 or 1) per
/// voxel, flat index VoxelIndex(ix, iy, iz) = (ix * 32 + iy) * 32 + iz (C order
/// [x][y][z]). A voxel is occupied by a solid when its centre VoxelCenter(ix, iy, iz)
/// is inside the solid; by the blade when the plate intersects the voxel's box.
///
/// Works the same on reconstructed meshes (perception/reconstruct.h) and on the
/// simulator's true meshes, so the two can be compared voxel by voxel.

#include <array>
#include <cstdint>
#include <vector>

#include "core/blade.h"
#include "core/geometry.h"
#include "core/pod_geometry.h"
#include "core/voxel_grid.h"

namespace stowsim::perception {

/// One 32^3 occupancy channel, VoxelIndex order, values 0 or 1.
using OccupancyGrid = std::vector<uint8_t>;

/// Sets (to 1) every voxel of `grid` (kVoxelCount bytes) whose centre is inside
/// the closed mesh `solid` (non-zero winding number, found by casting rays along
/// +z through the voxel-centre columns). Faces may wind either way as long as the
/// mesh is consistently oriented; an open mesh gives an undefined (but bounded)
/// result. Only columns under the mesh's bounds are visited.
void VoxelizeSolidInto(const TriangleMesh& solid, OccupancyGrid* grid);
/// The same into a fresh all-zero grid.
OccupancyGrid VoxelizeSolid(const TriangleMesh& solid);

/// Sets every voxel whose centre lies beyond one of the wall surfaces along its
/// outward normal, i.e. outside the bin interior. Each wall is an open n x n grid
/// whose triangles face into the bin (PodGeometry::NominalWall, the settled or
/// fitted walls); its normal axis and outward side are read from the winding, so
/// a mirrored wall works in any slot. Beyond a wall's rim its surface is extended
/// flat. Empty walls are skipped.
void VoxelizeBeyondWallsInto(const std::array<TriangleMesh, kNumWallFaces>& walls,
                             OccupancyGrid* grid);

/// O_occupy (walls, lip and objects) or, with `objects_only`, O_object: the
/// union of VoxelizeBeyondWallsInto(walls), VoxelizeSolid(lip) and
/// VoxelizeSolid(object) for every closed object mesh (in B).
OccupancyGrid VoxelizeMeshes(const std::array<TriangleMesh, kNumWallFaces>& walls,
                             const TriangleMesh& lip, const std::vector<TriangleMesh>& objects,
                             bool objects_only);

/// 1 for every voxel whose centre lies inside the nominal pod interior box
/// (x in [0, depth], |y| <= width / 2, z in [0, height]), 0 elsewhere: the
/// region where a reconstruction's objects and wall bulges are judged.
OccupancyGrid PodInteriorRegion(const PodGeometry& pod);

/// |a and b| / |a or b| over the voxels where `region` is set (1 when both are
/// empty there). All three grids hold kVoxelCount values.
double OccupancyIoU(const OccupancyGrid& a, const OccupancyGrid& b, const OccupancyGrid& region);

/// O_blade: 1 where the plate B(P, b) intersects the voxel's box
/// (core PlateIntersectsBox); only voxels within the plate's bounding box are tested.
OccupancyGrid VoxelizeBlade(const BladeSpec& spec, const BladePlacement& placement);

/// The network input, kTensorChannels x 32^3 floats in [channel][x][y][z] order
/// (data[c * kVoxelCount + VoxelIndex(ix, iy, iz)]), channels
/// [O_occupy, O_object, O_blade, M_occupy, M_object, M_blade] (VoxelChannel enum of
/// core/voxel_grid.h).
struct VoxelTensor {
  std::vector<float> data;
  float At(int channel, int ix, int iy, int iz) const {
    return data[static_cast<size_t>(channel) * kVoxelCount + VoxelIndex(ix, iy, iz)];
  }
};

/// Assembles the tensor. A masked channel is all zeros and its mask channel
/// M_x all ones; an unmasked channel copies its grid and M_x is all zeros
/// (DESIGN.md §5). A masked channel's grid may be empty. Throws
/// std::invalid_argument naming the channel when an unmasked grid does not hold
/// kVoxelCount values.
VoxelTensor BuildTensor(const OccupancyGrid& occupy, const OccupancyGrid& object,
                        const OccupancyGrid& blade, bool mask_occupy, bool mask_object,
                        bool mask_blade);

}  // namespace stowsim::perception
