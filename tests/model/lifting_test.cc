// The student's geometric lifting (model/lifting.h) against ray casts through
// K and X_BC: the crop pixel that shows a point is found the way the renderer
// sees it (project the point into the image with K and X_BC, cast that pixel's
// ray back, meet the face x = 0, take the crop pixel there), on cameras
// jittered like test_shift's.
#include "model/lifting.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/geometry.h"
#include "core/rng.h"
#include "core/voxel_grid.h"

namespace stowsim::model {
namespace {

struct Camera {
  CameraIntrinsics K;
  Eigen::Isometry3d X_BC;
};

/// A camera 0.35–0.55 m in front of the face, up to 6 cm off-centre, looking
/// at a point near the box centre (the shape of test_shift's jitter, wider).
Camera Jittered(uint64_t seed) {
  Rng rng(seed);
  Camera c;
  const Eigen::Vector3d eye(-rng.Uniform(0.35, 0.55), rng.Uniform(-0.06, 0.06),
                            0.15 + rng.Uniform(-0.06, 0.06));
  const Eigen::Vector3d target(0.15 + rng.Uniform(-0.03, 0.03), rng.Uniform(-0.03, 0.03),
                               0.15 + rng.Uniform(-0.03, 0.03));
  c.X_BC = LookAt(eye, target, Eigen::Vector3d::UnitZ());
  c.K.fx = c.K.fy = rng.Uniform(500, 560);
  return c;
}

/// The crop point (column, row in patch units) that shows q_B: q projected to
/// its pixel, that pixel's ray cast from the camera to the face x = 0.
Eigen::Vector2d CropPointByRayCast(const Camera& c, const Eigen::Vector3d& q_B) {
  const Eigen::Vector3d q_C = c.X_BC.inverse() * q_B;
  const Eigen::Vector2d px = c.K.Project(q_C);
  const Eigen::Vector3d d_B = c.X_BC.linear() * c.K.Ray(px.x(), px.y());
  const Eigen::Vector3d o_B = c.X_BC.translation();
  const Eigen::Vector3d h = o_B + (-o_B.x() / d_B.x()) * d_B;
  return {(0.15 - h.y()) / 0.30 * kPatchGrid, (0.30 - h.z()) / 0.30 * kPatchGrid};
}

int PatchOf(const Eigen::Vector2d& uv) {
  if (uv.x() < 0 || uv.x() >= kPatchGrid || uv.y() < 0 || uv.y() >= kPatchGrid) return kPatchCount;
  return static_cast<int>(uv.y()) * kPatchGrid + static_cast<int>(uv.x());
}

TEST(LiftingTest, EveryCellTakesThePatchItsRayCastLandsIn) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const Camera c = Jittered(seed);
    const Lifting l = LiftVoxelBox(c.X_BC.translation());
    ASSERT_EQ(l.patch.size(), static_cast<size_t>(kLiftCells));
    int mismatches = 0, inside = 0;
    for (int ix = 0; ix < kLiftGrid; ++ix) {
      for (int iy = 0; iy < kLiftGrid; ++iy) {
        for (int iz = 0; iz < kLiftGrid; ++iz) {
          const Eigen::Vector2d uv = CropPointByRayCast(c, LiftCellCenter(ix, iy, iz));
          // A centre within 1e-9 patch of a patch border may fall either way.
          const double fx = uv.x() - std::floor(uv.x()), fy = uv.y() - std::floor(uv.y());
          if (std::min(fx, 1 - fx) < 1e-9 || std::min(fy, 1 - fy) < 1e-9) continue;
          const int expected = PatchOf(uv);
          inside += expected != kPatchCount;
          mismatches += l.patch[LiftIndex(ix, iy, iz)] != expected;
        }
      }
    }
    EXPECT_EQ(mismatches, 0) << "seed " << seed;
    EXPECT_GT(inside, kLiftCells / 2) << "seed " << seed;
  }
}

TEST(LiftingTest, APatchGetsOnlyCellsItsPixelsRaysCross) {
  // March the rays of every crop pixel (128² crop, 8 x 8 per patch) through
  // the 16³ cells; each cell lifted from patch p must be crossed by a ray of p.
  const Camera c = Jittered(11);
  const Eigen::Vector3d o_B = c.X_BC.translation();
  const Lifting l = LiftVoxelBox(o_B);
  std::vector<std::set<int>> crossed(kPatchCount);
  constexpr int kCrop = 128, kSub = 2;  // 2 x 2 rays per crop pixel
  const double cell = 0.30 / kLiftGrid;
  for (int r = 0; r < kCrop * kSub; ++r) {
    for (int col = 0; col < kCrop * kSub; ++col) {
      const Eigen::Vector3d face(0, 0.15 - 0.30 * (col + 0.5) / (kCrop * kSub),
                                 0.30 - 0.30 * (r + 0.5) / (kCrop * kSub));
      // The ray the camera casts through the pixel that shows this face point.
      const Eigen::Vector2d px = c.K.Project(Eigen::Vector3d(c.X_BC.inverse() * face));
      const Eigen::Vector3d d = (c.X_BC.linear() * c.K.Ray(px.x(), px.y())).normalized();
      const int patch = (r / kSub / 8) * kPatchGrid + col / kSub / 8;
      for (double t = (face - o_B).norm(); t < 1.2; t += 0.0005) {
        const Eigen::Vector3d p = o_B + t * d;
        const Eigen::Vector3d g = (p - VoxelGridOrigin()) / cell;
        if (p.x() < 0 || g.x() >= kLiftGrid || g.y() < 0 || g.y() >= kLiftGrid || g.z() < 0 ||
            g.z() >= kLiftGrid) {
          if (p.x() >= 0.30) break;
          continue;
        }
        crossed[patch].insert(
            LiftIndex(static_cast<int>(g.x()), static_cast<int>(g.y()), static_cast<int>(g.z())));
      }
    }
  }
  int lifted = 0;
  for (int i = 0; i < kLiftCells; ++i) {
    const int p = static_cast<int>(l.patch[i]);
    if (p == kPatchCount) continue;
    ++lifted;
    EXPECT_TRUE(crossed[p].count(i)) << "cell " << i << " lifted from patch " << p;
  }
  EXPECT_GT(lifted, kLiftCells / 2);
}

TEST(LiftingTest, MirroringTheCameraMirrorsTheLifting) {
  const Eigen::Vector3d o(-0.42, 0.037, 0.19), m(o.x(), -o.y(), o.z());
  const Lifting a = LiftVoxelBox(o), b = LiftVoxelBox(m);
  auto feature = [](const Lifting& l, int k, int cell) {
    return l.features[static_cast<size_t>(k) * kLiftCells + cell];
  };
  for (int ix = 0; ix < kLiftGrid; ++ix) {
    for (int iy = 0; iy < kLiftGrid; ++iy) {
      for (int iz = 0; iz < kLiftGrid; ++iz) {
        const int i = LiftIndex(ix, iy, iz), j = LiftIndex(ix, kLiftGrid - 1 - iy, iz);
        const int64_t p = a.patch[i], q = b.patch[j];
        if (p == kPatchCount) {
          EXPECT_EQ(q, kPatchCount);
          continue;
        }
        EXPECT_EQ(q / kPatchGrid, p / kPatchGrid) << i;
        EXPECT_EQ(q % kPatchGrid, kPatchGrid - 1 - p % kPatchGrid) << i;
        for (int k = 0; k < kLiftFeatures; ++k) {
          const float sign = (k == 1 || k == 4 || k == 10) ? -1.0f : 1.0f;  // u, y, sin(πu)
          EXPECT_NEAR(feature(b, k, j), sign * feature(a, k, i), 1e-5) << "feature " << k;
        }
      }
    }
  }
}

TEST(LiftingTest, RaysThatMissTheFaceTakeTheOutsideToken) {
  // A camera far to the side sees the back of the box through points beside the face.
  const Lifting l = LiftVoxelBox(Eigen::Vector3d(-0.10, 0.40, 0.15));
  int outside = 0;
  for (int i = 0; i < kLiftCells; ++i) {
    if (l.patch[i] == kPatchCount) {
      ++outside;
      EXPECT_EQ(l.features[14 * kLiftCells + i], 1.0f);
    }
  }
  EXPECT_GT(outside, 0);
  EXPECT_LT(outside, kLiftCells);
}

TEST(LiftingTest, ACameraBehindTheFaceIsRefused) {
  EXPECT_THROW(LiftVoxelBox(Eigen::Vector3d(0.01, 0, 0.15)), std::invalid_argument);
  EXPECT_THROW(LiftVoxelBox(Eigen::Vector3d(-0.4, NAN, 0.15)), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::model
