// The blade model: dimensions from the URDF, profile samples, and the
// plate-versus-voxel test against point-sampled ground truth.
#include "core/blade.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/rng.h"

namespace stowsim {
namespace {

TEST(BladeTest, SpecComesFromTheUrdf) {
  const BladeSpec spec = LoadBladeSpec(std::string(STOWSIM_SOURCE_ROOT) + "/assets/blade.urdf");
  EXPECT_DOUBLE_EQ(spec.height, 0.08);
  EXPECT_DOUBLE_EQ(spec.thickness, 0.004);
  EXPECT_DOUBLE_EQ(spec.max_extension, 0.30);
  EXPECT_THROW(LoadBladeSpec("/nonexistent.urdf"), InputError);
}

TEST(BladeTest, SamplesCoverThreeProfilesAtMost5mmApart) {
  const BladeSpec spec;
  const BladePlacement p = StraightPlacement(-0.02, 0.03, 0.1, M_PI / 2, 0.2);
  const auto samples = BladeSamples(spec, p, 0.005);
  ASSERT_EQ(samples.size() % 3, 0u);
  const size_t n = samples.size() / 3;
  EXPECT_EQ(n, 41u);  // 0.2 m / 5 mm = 40 intervals
  // Rolled 90 degrees: the plate's height runs along y; the top edge is at y = -h/2... or +h/2.
  EXPECT_NEAR(std::abs(samples[0].y() - 0.03), spec.height / 2, 1e-12);
  EXPECT_NEAR(samples[n].y(), 0.03, 1e-12);             // centre line
  EXPECT_NEAR(samples[n - 1].x(), -0.02 + 0.2, 1e-12);  // tip
  EXPECT_TRUE(samples[n - 1].isApprox(p.TipInB() + (samples[0] - samples[n]), 1e-12));
  for (size_t i = 1; i < n; ++i) EXPECT_LE((samples[i] - samples[i - 1]).norm(), 0.005 + 1e-12);
}

TEST(BladeTest, PlateBoxTestAgreesWithPointSampling) {
  // Ground truth by dense sampling of the plate: a box intersects the plate if a
  // sample lies inside it. Boxes are chosen well clear of the boundary case.
  const BladeSpec spec;
  Rng rng(42);
  int agree = 0, total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const BladePlacement p = StraightPlacement(0, rng.Uniform(-0.05, 0.05), rng.Uniform(0.05, 0.15),
                                               rng.Uniform(-M_PI, M_PI), rng.Uniform(0.05, 0.25));
    const Eigen::Vector3d lo(rng.Uniform(-0.02, 0.25), rng.Uniform(-0.08, 0.08),
                             rng.Uniform(0.02, 0.2));
    const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(0.009375);
    bool sampled = false;
    for (double x = 0; x <= p.extension && !sampled; x += 0.0005) {
      for (double y = -spec.thickness / 2; y <= spec.thickness / 2 + 1e-12 && !sampled;
           y += spec.thickness / 4) {
        for (double z = -spec.height / 2; z <= spec.height / 2 + 1e-12 && !sampled; z += 0.0005) {
          const Eigen::Vector3d q = p.X_BP * Eigen::Vector3d(x, y, z);
          sampled = (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all();
        }
      }
    }
    const bool exact = PlateIntersectsBox(spec, p, lo, hi);
    // Sampling can only miss intersections (never invent one).
    if (sampled) {
      EXPECT_TRUE(exact) << "trial " << trial;
    }
    agree += (sampled == exact);
    ++total;
  }
  EXPECT_GE(agree, total - 3);  // misses only on sliver overlaps below the sampling step
}

}  // namespace
}  // namespace stowsim
