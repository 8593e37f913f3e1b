// The replay's motion profile (validator/internal/motion_profile.h): the
// trapezoidal profile at its phase boundaries, its symmetry, zero-length and
// short moves, and the placement reference built on it.
#include "validator/internal/motion_profile.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "validator/internal/blade_plate.h"

namespace stowsim::validator {
namespace {

using internal::ReferenceMotion;
using internal::TrapezoidalProfile;
constexpr double kRamp = TrapezoidalProfile::kRamp;

TEST(TrapezoidalProfileTest, PositionsAndVelocitiesAtThePhaseBoundaries) {
  const double cruise = 0.5;
  const TrapezoidalProfile profile(cruise);
  const double T = profile.duration();
  EXPECT_DOUBLE_EQ(T, cruise + kRamp);
  EXPECT_EQ(profile.Position(0), 0);
  EXPECT_EQ(profile.Position(T), 1);
  EXPECT_EQ(profile.Position(-1), 0);
  EXPECT_EQ(profile.Position(T + 1), 1);
  EXPECT_EQ(profile.Velocity(0), 0);
  EXPECT_EQ(profile.Velocity(T), 0);
  // The ramps end and start at the top speed 1 / cruise, covering kRamp / 2
  // of it each; the position is continuous across both boundaries.
  const double top = 1 / cruise;
  EXPECT_NEAR(profile.Velocity(kRamp), top, 1e-12);
  EXPECT_NEAR(profile.Velocity(T - kRamp), top, 1e-12);
  EXPECT_NEAR(profile.Position(kRamp), top * kRamp / 2, 1e-12);
  EXPECT_NEAR(profile.Position(T - kRamp), 1 - top * kRamp / 2, 1e-12);
  for (const double boundary : {kRamp, T - kRamp}) {
    EXPECT_NEAR(profile.Position(boundary - 1e-9), profile.Position(boundary + 1e-9), 1e-8);
    EXPECT_NEAR(profile.Velocity(boundary - 1e-9), profile.Velocity(boundary + 1e-9), 1e-6);
  }
}

TEST(TrapezoidalProfileTest, VelocityIsTheDerivativeOfPositionAndNeverAboveTheTopSpeed) {
  const TrapezoidalProfile profile(0.37);
  const double h = 1e-6;
  for (double t = h; t < profile.duration() - h; t += 0.01) {
    const double slope = (profile.Position(t + h) - profile.Position(t - h)) / (2 * h);
    EXPECT_NEAR(profile.Velocity(t), slope, 1e-5) << "t = " << t;
    EXPECT_LE(profile.Velocity(t), 1 / 0.37 + 1e-12);
    EXPECT_GE(profile.Velocity(t), 0);
  }
}

TEST(TrapezoidalProfileTest, IsSymmetricAboutItsMidpoint) {
  for (const double cruise : {0.0, 0.05, 0.1, 0.73}) {
    const TrapezoidalProfile profile(cruise);
    const double T = profile.duration();
    for (double t = 0; t <= T; t += T / 97) {
      EXPECT_NEAR(profile.Position(T - t), 1 - profile.Position(t), 1e-12) << cruise << " " << t;
      EXPECT_NEAR(profile.Velocity(T - t), profile.Velocity(t), 1e-9) << cruise << " " << t;
    }
    EXPECT_NEAR(profile.Position(T / 2), 0.5, 1e-12);
  }
}

TEST(TrapezoidalProfileTest, ZeroLengthAndShortMovesRampUpAndDownOverTwoRamps) {
  for (const double cruise : {0.0, kRamp / 2}) {
    const TrapezoidalProfile profile(cruise);
    EXPECT_DOUBLE_EQ(profile.duration(), 2 * kRamp);
    // No cruise phase: the top speed 1 / kRamp is reached only at the midpoint.
    EXPECT_NEAR(profile.Velocity(kRamp), 1 / kRamp, 1e-9);
    EXPECT_NEAR(profile.Position(kRamp), 0.5, 1e-12);
  }
}

BladePlacement Placement(double x, double y, double z, double roll, double extension) {
  return StraightPlacement(x, y, z, roll, extension);
}

TEST(ReferenceMotionTest, StartsAtFromEndsAtToAndHoldsThere) {
  const BladePlacement from = Placement(-0.07, 0.02, 0.1, 0, 0);
  const BladePlacement to = Placement(-0.02, -0.03, 0.12, 0.4, 0.2);
  const ReferenceMotion motion(from, to, 0.3, 1.0, 0.3);
  const BladePlacement start = motion.At(0), end = motion.At(motion.duration());
  EXPECT_TRUE(start.X_BP.isApprox(from.X_BP, 1e-12));
  EXPECT_DOUBLE_EQ(start.extension, from.extension);
  EXPECT_TRUE(end.X_BP.isApprox(to.X_BP, 1e-12));
  EXPECT_DOUBLE_EQ(end.extension, to.extension);
  EXPECT_TRUE(motion.At(motion.duration() + 5).X_BP.isApprox(to.X_BP, 1e-12));
}

TEST(ReferenceMotionTest, ZeroLengthMoveStaysPutForTwoRamps) {
  const BladePlacement p = Placement(-0.02, 0.05, 0.08, 0.2, 0.15);
  const ReferenceMotion motion(p, p, 0.3, 1.0, 0.3);
  EXPECT_DOUBLE_EQ(motion.duration(), 2 * kRamp);
  for (double t = 0; t <= motion.duration(); t += 0.01) {
    const BladePlacement at = motion.At(t);
    EXPECT_TRUE(at.X_BP.isApprox(p.X_BP, 1e-14)) << t;
    EXPECT_NEAR(at.extension, p.extension, 1e-15);
  }
}

/// The fastest speed (m/s) of the root and of the tip over the motion,
/// by finite differences.
void FastestSpeeds(const ReferenceMotion& motion, double length, double* root, double* tip) {
  const double dt = 1e-4;
  *root = *tip = 0;
  for (double t = 0; t < motion.duration(); t += dt) {
    const BladePlacement a = motion.At(t), b = motion.At(t + dt);
    *root = std::max(*root, (b.X_BP.translation() - a.X_BP.translation()).norm() / dt);
    const Eigen::Vector3d tip_a =
        internal::PlateBodyPose(a, length) * internal::PlateTipInS(length);
    const Eigen::Vector3d tip_b =
        internal::PlateBodyPose(b, length) * internal::PlateTipInS(length);
    *tip = std::max(*tip, (tip_b - tip_a).norm() / dt);
  }
}

TEST(ReferenceMotionTest, TheFartherOfRootAndTipCruisesAtTheSpeedLimit) {
  const double L = 0.3, speed = 0.3;
  double root = 0, tip = 0;
  // The root moves 12 cm: it sets the pace; the extension does not change.
  const ReferenceMotion translate(Placement(-0.14, 0, 0.1, 0, 0.1),
                                  Placement(-0.02, 0, 0.1, 0, 0.1), speed, 1.0, L);
  EXPECT_NEAR(translate.duration(), 0.12 / speed + kRamp, 1e-12);
  FastestSpeeds(translate, L, &root, &tip);
  EXPECT_NEAR(root, speed, 1e-3);
  EXPECT_LE(root, speed * (1 + 1e-6));
  // Only the extension grows 15 cm: the tip sets the pace, the root stays.
  const ReferenceMotion extend(Placement(-0.02, 0, 0.1, 0, 0.05), Placement(-0.02, 0, 0.1, 0, 0.2),
                               speed, 1.0, L);
  EXPECT_NEAR(extend.duration(), 0.15 / speed + kRamp, 1e-12);
  FastestSpeeds(extend, L, &root, &tip);
  EXPECT_LT(root, 1e-9);
  EXPECT_NEAR(tip, speed, 1e-3);
  EXPECT_LE(tip, speed * (1 + 1e-6));
}

TEST(ReferenceMotionTest, APureTurnIsPacedByTheAngularSpeed) {
  const ReferenceMotion turn(Placement(-0.02, 0, 0.1, 0, 0), Placement(-0.02, 0, 0.1, 0.8, 0), 0.3,
                             2.0, 0.3);
  EXPECT_NEAR(turn.duration(), 0.8 / 2.0 + kRamp, 1e-9);
  // Halfway through the profile the plate has turned halfway (slerp).
  const BladePlacement mid = turn.At(turn.duration() / 2);
  EXPECT_NEAR(Eigen::AngleAxisd(mid.X_BP.linear()).angle(), 0.4, 1e-9);
}

}  // namespace
}  // namespace stowsim::validator
