// Voxelization of meshes and the blade into the 32^3 grid, and the 6-channel
// tensor. Invariants:
//  - O_blade of a placement holds every voxel whose centre lies inside the plate,
//    and only voxels that the plate's box touches; aligned with the grid it holds
//    exactly the voxels the plate covers;
//  - mirroring a scene in y (vertices y -> -y, winding flipped, the blade pose
//    conjugated by the mirror) mirrors every channel: voxel (ix, iy, iz) <->
//    (ix, 31 - iy, iz);
//  - a masked channel is zero and its mask channel one (DESIGN.md §5).
#include "perception/voxelize.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/voxel_grid.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception {
namespace {

using ::testing::HasSubstr;

int Count(const OccupancyGrid& g) {
  int n = 0;
  for (const uint8_t v : g) n += v;
  return n;
}

/// Whether p_B lies inside the plate (closed box in the blade frame).
bool InsidePlate(const BladeSpec& spec, const BladePlacement& placement,
                 const Eigen::Vector3d& p_B) {
  const Eigen::Vector3d q = placement.X_BP.inverse() * p_B;
  return q.x() >= 0 && q.x() <= placement.extension && std::abs(q.y()) <= spec.thickness / 2 &&
         std::abs(q.z()) <= spec.height / 2;
}

TEST(VoxelizeBladeTest, MatchesTheAnalyticPlate) {
  const BladeSpec spec;  // 8 cm x 4 mm plate
  const BladePlacement placement = StraightPlacement(0.012, 0.023, 0.11, 0.35, 0.17);
  const OccupancyGrid blade = VoxelizeBlade(spec, placement);
  ASSERT_EQ(blade.size(), static_cast<size_t>(kVoxelCount));
  for (int ix = 0; ix < kVoxels; ++ix) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        if (InsidePlate(spec, placement, VoxelCenter(ix, iy, iz))) {
          EXPECT_TRUE(blade[VoxelIndex(ix, iy, iz)]) << ix << " " << iy << " " << iz;
        }
      }
    }
  }
  // Dense samples of the plate: each lies in a set voxel, and each set voxel
  // (grown by 1 mm, for contacts a sample grid can miss) holds a sample.
  OccupancyGrid hit(kVoxelCount, 0);
  const Eigen::Vector3d slack = Eigen::Vector3d::Constant(0.001);
  std::vector<Eigen::Vector3d> samples;
  for (double x = 0; x <= placement.extension + 1e-12; x += 0.0005) {
    for (double y = -spec.thickness / 2; y <= spec.thickness / 2 + 1e-12; y += spec.thickness / 4) {
      for (double z = -spec.height / 2; z <= spec.height / 2 + 1e-12; z += 0.0005) {
        samples.push_back(placement.X_BP * Eigen::Vector3d(x, y, z));
      }
    }
  }
  for (const Eigen::Vector3d& p : samples) {
    const Eigen::Vector3d f = (p - VoxelGridOrigin()) / kVoxelSize;
    const int ix = static_cast<int>(std::floor(f.x())), iy = static_cast<int>(std::floor(f.y())),
              iz = static_cast<int>(std::floor(f.z()));
    if (ix < 0 || iy < 0 || iz < 0 || ix >= kVoxels || iy >= kVoxels || iz >= kVoxels) continue;
    EXPECT_TRUE(blade[VoxelIndex(ix, iy, iz)])
        << "sample in voxel " << ix << " " << iy << " " << iz;
    hit[VoxelIndex(ix, iy, iz)] = 1;
  }
  for (int ix = 0; ix < kVoxels; ++ix) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        const int i = VoxelIndex(ix, iy, iz);
        if (!blade[i] || hit[i]) continue;
        const Eigen::AlignedBox3d grown(VoxelLower(ix, iy, iz) - slack,
                                        VoxelUpper(ix, iy, iz) + slack);
        bool near = false;
        for (const Eigen::Vector3d& p : samples) near |= grown.contains(p);
        EXPECT_TRUE(near) << "voxel " << ix << " " << iy << " " << iz
                          << " set but far from the plate";
      }
    }
  }
}

TEST(VoxelizeBladeTest, GridAlignedPlateCoversExactlyItsVoxels) {
  // A plate 16 x 2 x 8 voxels, its faces 1 um inside voxel faces: it covers
  // exactly plate volume / voxel volume voxels.
  const double k = kVoxelSize, eps = 1e-6;
  BladeSpec spec;
  spec.thickness = 2 * k - 2 * eps;
  spec.height = 8 * k - 2 * eps;
  const Eigen::Vector3d o = VoxelGridOrigin();
  const BladePlacement placement =
      StraightPlacement(o.x() + 4 * k + eps, o.y() + 15 * k, o.z() + 12 * k, 0.0, 16 * k - 2 * eps);
  const OccupancyGrid blade = VoxelizeBlade(spec, placement);
  const double volume = placement.extension * spec.thickness * spec.height;
  EXPECT_EQ(Count(blade), 16 * 2 * 8);
  EXPECT_NEAR(Count(blade), volume / (k * k * k),
              0.1);  // the 1 um insets shrink the volume a little
  for (int ix = 4; ix < 20; ++ix) {
    for (int iy = 14; iy < 16; ++iy) {
      for (int iz = 8; iz < 16; ++iz) EXPECT_TRUE(blade[VoxelIndex(ix, iy, iz)]);
    }
  }
}

TEST(VoxelizeBladeTest, PlateOutsideTheGridSetsNothing) {
  const BladeSpec spec;
  EXPECT_EQ(Count(VoxelizeBlade(spec, StraightPlacement(-0.5, 0, 0.1, 0, 0.1))), 0);
}

TEST(VoxelizeSolidTest, BoxSetsTheVoxelsWhoseCentreIsInside) {
  const Eigen::Vector3d lo(0.031, -0.052, 0.0), hi(0.143, 0.061, 0.087);
  const OccupancyGrid grid = VoxelizeSolid(BoxMesh(lo, hi));
  TriangleMesh inverted = BoxMesh(lo, hi);
  for (Eigen::Vector3i& t : inverted.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(VoxelizeSolid(inverted), grid) << "winding must not matter";
  for (int ix = 0; ix < kVoxels; ++ix) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        const Eigen::Vector3d c = VoxelCenter(ix, iy, iz);
        const bool inside = (c.array() > lo.array()).all() && (c.array() < hi.array()).all();
        EXPECT_EQ(grid[VoxelIndex(ix, iy, iz)], inside ? 1 : 0) << ix << " " << iy << " " << iz;
      }
    }
  }
}

TEST(VoxelizeWallsTest, NominalWallsFillEverythingOutsideTheInterior) {
  PodGeometry pod;
  pod.width = 0.25;
  pod.height = 0.23;
  pod.depth = 0.27;
  std::array<TriangleMesh, kNumWallFaces> walls;
  for (int f = 0; f < kNumWallFaces; ++f) walls[f] = pod.NominalWall(static_cast<WallFace>(f), 13);
  const OccupancyGrid grid = VoxelizeMeshes(walls, pod.LipMesh(), {}, false);
  for (int ix = 0; ix < kVoxels; ++ix) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        const Eigen::Vector3d c = VoxelCenter(ix, iy, iz);
        const bool outside =
            c.x() > pod.depth || std::abs(c.y()) > pod.width / 2 || c.z() > pod.height || c.z() < 0;
        EXPECT_EQ(grid[VoxelIndex(ix, iy, iz)], outside ? 1 : 0) << ix << " " << iy << " " << iz;
      }
    }
  }
  EXPECT_EQ(Count(VoxelizeMeshes(walls, pod.LipMesh(), {}, true)), 0) << "objects only";
}

/// The scene mirrored in y: y -> -y on every vertex, triangle winding flipped.
TriangleMesh MirroredInY(TriangleMesh m) {
  for (Eigen::Vector3d& v : m.vertices) v.y() = -v.y();
  for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

VoxelTensor SceneTensor(const std::array<TriangleMesh, kNumWallFaces>& walls,
                        const TriangleMesh& lip, const std::vector<TriangleMesh>& items,
                        const BladeSpec& spec, const BladePlacement& placement) {
  return BuildTensor(VoxelizeMeshes(walls, lip, items, false),
                     VoxelizeMeshes(walls, lip, items, true), VoxelizeBlade(spec, placement), false,
                     false, false);
}

TEST(VoxelizeTensorTest, MirroringTheSceneInYMirrorsEveryChannel) {
  const sim::SceneConfig config =
      sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/deformed.yaml");
  const sim::Scene scene = sim::GenerateScene(config, 4);
  std::vector<TriangleMesh> items, mirrored_items;
  for (const sim::SceneItem& item : scene.items) {
    items.push_back(item.MeshInB());
    mirrored_items.push_back(MirroredInY(items.back()));
  }
  // Walls keep their slots: the voxelizer reads each wall's side from its winding.
  std::array<TriangleMesh, kNumWallFaces> mirrored_walls;
  for (int f = 0; f < kNumWallFaces; ++f) mirrored_walls[f] = MirroredInY(scene.walls[f]);
  const BladeSpec spec;
  const BladePlacement placement = StraightPlacement(0.01, 0.037, 0.093, 0.41, 0.19);
  Eigen::Isometry3d mirror = Eigen::Isometry3d::Identity();
  mirror.linear().diagonal() << 1, -1, 1;
  BladePlacement mirrored_placement = placement;
  mirrored_placement.X_BP = mirror * placement.X_BP * mirror;  // still a proper rotation

  const VoxelTensor a = SceneTensor(scene.walls, scene.lip, items, spec, placement);
  const VoxelTensor b =
      SceneTensor(mirrored_walls, MirroredInY(scene.lip), mirrored_items, spec, mirrored_placement);
  int mismatches = 0, set[3] = {0, 0, 0};
  for (int c = 0; c < kTensorChannels; ++c) {
    for (int ix = 0; ix < kVoxels; ++ix) {
      for (int iy = 0; iy < kVoxels; ++iy) {
        for (int iz = 0; iz < kVoxels; ++iz) {
          mismatches += a.At(c, ix, iy, iz) != b.At(c, ix, MirrorY(iy), iz);
          if (c < 3) set[c] += a.At(c, ix, iy, iz) > 0;
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  // The check means something only if every occupancy channel holds voxels.
  EXPECT_GT(set[kOccupy], set[kObject]);
  EXPECT_GT(set[kObject], 100);
  EXPECT_GT(set[kBlade], 20);
}

TEST(VoxelizeTensorTest, MaskedChannelsAreZeroWithTheirMaskChannelOne) {
  OccupancyGrid grids[3];
  for (int c = 0; c < 3; ++c) {
    grids[c].assign(kVoxelCount, 0);
    for (int i = c; i < kVoxelCount; i += 7 + c) grids[c][i] = 1;
  }
  for (int pattern = 0; pattern < 8; ++pattern) {
    const bool masked[3] = {(pattern & 1) != 0, (pattern & 2) != 0, (pattern & 4) != 0};
    const VoxelTensor t =
        BuildTensor(grids[0], grids[1], grids[2], masked[0], masked[1], masked[2]);
    ASSERT_EQ(t.data.size(), static_cast<size_t>(kTensorChannels) * kVoxelCount);
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < kVoxelCount; ++i) {
        const float value = t.data[static_cast<size_t>(c) * kVoxelCount + i];
        const float mask = t.data[static_cast<size_t>(c + 3) * kVoxelCount + i];
        ASSERT_EQ(value, masked[c] ? 0.0f : static_cast<float>(grids[c][i]))
            << "pattern " << pattern << " channel " << c << " voxel " << i;
        ASSERT_EQ(mask, masked[c] ? 1.0f : 0.0f) << "pattern " << pattern << " channel " << c;
      }
    }
  }
}

TEST(VoxelizeTensorTest, MaskedChannelMayBeEmptyButAnUnmaskedOneMustBeFull) {
  const OccupancyGrid full(kVoxelCount, 1), empty;
  EXPECT_NO_THROW(BuildTensor(full, full, empty, false, false, true));
  try {
    BuildTensor(full, empty, full, false, false, false);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("object grid has 0 values, must have 32768"));
  }
}

TEST(VoxelizeTest, OccupancyIoUCountsOnlyTheRegion) {
  OccupancyGrid a(kVoxelCount, 0), b(kVoxelCount, 0), region(kVoxelCount, 0);
  a[0] = a[1] = 1;  // a = {0, 1}
  b[0] = b[2] = 1;  // b = {0, 2}: intersection {0}, union {0, 1, 2}
  a[5] = 1;         // outside the region below: ignored
  region[0] = region[1] = region[2] = region[3] = 1;
  EXPECT_DOUBLE_EQ(OccupancyIoU(a, b, region), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(OccupancyIoU(a, b, OccupancyGrid(kVoxelCount, 1)), 1.0 / 4.0);
  EXPECT_DOUBLE_EQ(
      OccupancyIoU(OccupancyGrid(kVoxelCount, 0), OccupancyGrid(kVoxelCount, 0), region), 1.0);
}

TEST(VoxelizeTest, PodInteriorRegionHoldsTheVoxelCentresInsideThePod) {
  PodGeometry pod;
  pod.depth = 0.27;
  pod.width = 0.26;
  pod.height = 0.24;
  const OccupancyGrid region = PodInteriorRegion(pod);
  // Centres at (i + 0.5) * 9.375 mm from the grid corner: x <= 0.27 keeps ix 0..28,
  // |y| <= 0.13 keeps iy 2..29, z <= 0.24 keeps iz 0..25.
  EXPECT_EQ(std::count(region.begin(), region.end(), 1), 29 * 28 * 26);
  EXPECT_EQ(region[VoxelIndex(28, 2, 25)], 1);
  EXPECT_EQ(region[VoxelIndex(29, 16, 0)], 0);
  EXPECT_EQ(region[VoxelIndex(0, 1, 0)], 0);
  EXPECT_EQ(region[VoxelIndex(0, 30, 0)], 0);
  EXPECT_EQ(region[VoxelIndex(0, 16, 26)], 0);
}

}  // namespace
}  // namespace stowsim::perception
