#pragma once
// Synthetic voxel scenes for the model tests: a floor, a few boxes and one
// straight plate in the free space between them. Faster than generating
// episodes, and the plate's O_blade uses perception's VoxelizeBlade rule.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "core/blade.h"
#include "core/rng.h"
#include "core/voxel_grid.h"
#include "model/plan/sample_source.h"
#include "model/pose_extraction.h"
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

/// The first occupied layer ix along +x of column (iy, iz), or kVoxels if none.
inline int FirstOccupied(const VoxelSample& s, int iy, int iz) {
  for (int ix = 0; ix < kVoxels; ++ix) {
    if (s.occupy[VoxelIndex(ix, iy, iz)]) return ix;
  }
  return kVoxels;
}

/// What the RGB and point-cloud baselines see of a synthetic scene, drawn from
/// its voxels so that mirroring the voxels in y mirrors the views exactly:
///  - rgb: the front view of the field of view as model/plan/sample_source.h lays
///    it out (column c at y = 0.15 - 0.30 (c + 0.5) / S, row r at z = 0.30 -
///    0.30 (r + 0.5) / S), coloured by the depth of the first occupied voxel
///    and whether it is an object;
///  - points: the front-face centre of the first occupied voxel of every
///    column, cycled to kPointCount in column order;
///  - production: the scene's plate placement.
inline void AddViews(SyntheticScene* scene) {
  VoxelSample& s = scene->sample;
  const int size = kRgbCropSize;
  s.rgb.assign(static_cast<size_t>(size * size * 3), 0);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      const double y = 0.15 - 0.30 * (c + 0.5) / size, z = 0.30 - 0.30 * (r + 0.5) / size;
      const int iy = static_cast<int>((y + 0.15) / kVoxelSize),
                iz = static_cast<int>(z / kVoxelSize);
      const int ix = FirstOccupied(s, iy, iz);
      uint8_t* px = &s.rgb[(r * size + c) * 3];
      if (ix == kVoxels) continue;
      const bool object = s.object[VoxelIndex(ix, iy, iz)];
      px[0] = object ? 220 : 120;
      px[1] = static_cast<uint8_t>(40 + 6 * ix);
      px[2] = object ? 60 : 120;
    }
  }
  std::vector<float> front;
  for (int iy = 0; iy < kVoxels; ++iy) {
    for (int iz = 0; iz < kVoxels; ++iz) {
      const int ix = FirstOccupied(s, iy, iz);
      if (ix == kVoxels) continue;
      const Eigen::Vector3d c = VoxelCenter(ix, iy, iz);
      front.insert(front.end(), {static_cast<float>(ix * kVoxelSize), static_cast<float>(c.y()),
                                 static_cast<float>(c.z())});
    }
  }
  s.points.clear();
  for (size_t i = 0; s.points.size() < static_cast<size_t>(kPointCount * 3);
       i = (i + 3) % front.size()) {
    s.points.insert(s.points.end(), front.begin() + i, front.begin() + i + 3);
  }
  s.production = scene->placement;
  s.has_production = true;
}

/// The student's inputs (model/student.h) for a scene with AddViews: a camera
/// centred 0.45 m in front of the face, level with its middle, and a teacher
/// that puts 0.9 on the blade and 0.05 elsewhere.
inline void AddStudentInputs(SyntheticScene* scene) {
  VoxelSample& s = scene->sample;
  s.camera_B = Eigen::Vector3d(-0.45, 0.0, 0.15);
  s.has_camera = true;
  s.teacher.resize(s.blade.size());
  for (size_t v = 0; v < s.blade.size(); ++v) s.teacher[v] = s.blade[v] ? 230 : 13;
}

/// MakeScene with AddViews.
inline SyntheticScene MakeSceneWithViews(uint64_t seed) {
  SyntheticScene s = MakeScene(seed);
  AddViews(&s);
  return s;
}

/// `n` scenes with views and the student's inputs (seeds first, first + 1, …),
/// episodes 0..n-1.
inline std::vector<VoxelSample> StudentScenes(int n, uint64_t first) {
  std::vector<VoxelSample> out;
  for (int i = 0; i < n; ++i) {
    SyntheticScene s = MakeSceneWithViews(first + i);
    AddStudentInputs(&s);
    s.sample.episode = static_cast<uint64_t>(i);
    out.push_back(s.sample);
  }
  return out;
}

/// The larger of the root and tip distances between two placements (m).
inline double Distance(const BladePlacement& a, const BladePlacement& b) {
  return std::max((a.X_BP.translation() - b.X_BP.translation()).norm(),
                  (a.TipInB() - b.TipInB()).norm());
}

/// Rotation angle between two placements' roots (degrees), modulo the plate's
/// 180° roll symmetry.
inline double AngleDeg(const BladePlacement& a, const BladePlacement& b) {
  constexpr double kPi = 3.14159265358979323846;
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d ra = a.X_BP.linear(), rb = b.X_BP.linear();
  const double d1 = Eigen::AngleAxisd(ra.transpose() * rb).angle();
  const double d2 = Eigen::AngleAxisd(ra.transpose() * rb * flip).angle();
  return std::min(d1, d2) * 180 / kPi;
}

}  // namespace stowsim::model::testing
