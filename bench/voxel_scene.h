#pragma once
// A synthetic voxel scene for the model benchmarks: a floor, four boxes and
// one straight plate, seeded.

#include <cstdint>

#include "core/blade.h"
#include "core/rng.h"
#include "core/voxel_grid.h"
#include "model/plan/sample_source.h"
#include "model/pose_extraction.h"

namespace stowsim::bench {

/// A synthetic scene: a floor, a few boxes and one plate, as a VoxelSample.
inline stowsim::model::VoxelSample Scene(uint64_t seed) {
  using namespace stowsim;
  Rng rng(seed);
  model::VoxelSample s;
  s.occupy.assign(kVoxelCount, 0);
  s.object.assign(kVoxelCount, 0);
  s.blade.assign(kVoxelCount, 0);
  for (int ix = 0; ix < kVoxels; ++ix)
    for (int iy = 0; iy < kVoxels; ++iy) s.occupy[VoxelIndex(ix, iy, 0)] = 1;
  for (int b = 0; b < 4; ++b) {
    const int x0 = rng.UniformInt(0, 24), y0 = rng.UniformInt(0, 24), z1 = rng.UniformInt(3, 12);
    for (int ix = x0; ix < x0 + 8; ++ix)
      for (int iy = y0; iy < y0 + 8; ++iy)
        for (int iz = 1; iz < z1; ++iz)
          s.occupy[VoxelIndex(ix, iy, iz)] = s.object[VoxelIndex(ix, iy, iz)] = 1;
  }
  const BladePlacement p = StraightPlacement(kRootX, rng.Uniform(-0.1, 0.1), rng.Uniform(0.05, 0.2),
                                             rng.Uniform(0, 3.14), rng.Uniform(0.1, 0.28));
  for (int v : model::StraightPlateFootprint(BladeSpec{}, p)) s.blade[v] = 1;
  return s;
}

}  // namespace stowsim::bench
