#pragma once
// Synthetic voxel scenes for the model tests: a floor, a few boxes and one
// straight plate in the free space between them. Faster than generating
// episodes, and the plate's O_blade uses perception's VoxelizeBlade rule.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/blade.h"
#include "core/rng.h"
#include "core/voxel_grid.h"
#include "model/pose_extraction.h"
#include "model/sample_source.h"
#include "perception/voxelize.h"

namespace stowsim::model::testing {

struct SyntheticScene {
  VoxelSample sample;
  BladePlacement placement;
};

inline SyntheticScene MakeScene(uint64_t seed) {
  Rng rng(seed);
  SyntheticScene s;
  s.placement = StraightPlacement(kRootX, rng.Uniform(-0.09, 0.09), rng.Uniform(0.06, 0.2),
                                  rng.Uniform(0, 3.1), rng.Uniform(0.12, 0.26));
  s.sample.episode = seed;
  s.sample.blade = perception::VoxelizeBlade(BladeSpec{}, s.placement);
  s.sample.occupy.assign(kVoxelCount, 0);
  s.sample.object.assign(kVoxelCount, 0);
  for (int ix = 0; ix < kVoxels; ++ix)
    for (int iy = 0; iy < kVoxels; ++iy) s.sample.occupy[VoxelIndex(ix, iy, 0)] = 1;
  for (int b = 0; b < 6; ++b) {
    const int x0 = static_cast<int>(rng.UniformInt(0, 24)),
              y0 = static_cast<int>(rng.UniformInt(0, 26));
    const int z1 = static_cast<int>(rng.UniformInt(4, 20));
    for (int ix = x0; ix < x0 + 8; ++ix)
      for (int iy = y0; iy < y0 + 6; ++iy)
        for (int iz = 1; iz < z1; ++iz) {
          const int v = VoxelIndex(ix, iy, iz);
          if (s.sample.blade[v]) continue;  // boxes leave the plate's voxels free
          s.sample.occupy[v] = s.sample.object[v] = 1;
        }
  }
  return s;
}

/// Mirrors a 32^3 grid in y (iy <-> 31 - iy).
template <typename T>
std::vector<T> MirrorGrid(const std::vector<T>& g) {
  std::vector<T> out(g.size());
  for (int ix = 0; ix < kVoxels; ++ix)
    for (int iy = 0; iy < kVoxels; ++iy)
      for (int iz = 0; iz < kVoxels; ++iz)
        out[VoxelIndex(ix, MirrorY(iy), iz)] = g[VoxelIndex(ix, iy, iz)];
  return out;
}

}  // namespace stowsim::model::testing
