// The replay's blade controller (validator/internal/blade_controller.h): the
// force-limited PD tracking law on constructed plate states, and the
// admittance law of wall following on a constructed contact (a linear spring
// wall).
#include "validator/internal/blade_controller.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using internal::PlateState;
using internal::TrackingGains;
using internal::WallFollower;

constexpr double kDt = 1.0 / 240;

Isometry3d At(const Vector3d& p_BS) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = p_BS;
  return X;
}

PlateState Plate(const Vector3d& p_BS, const Vector3d& v_BS = Vector3d::Zero()) {
  PlateState plate;
  plate.X_BS = At(p_BS);
  plate.v_BS = v_BS;
  plate.mass = 0.5;
  plate.I_BS = Eigen::Vector3d(1e-4, 4e-3, 4e-3).asDiagonal();
  return plate;
}

TEST(TrackReferenceTest, APlateAtRestOnAStillReferenceFeelsNothing) {
  const Vector3d p(0.1, 0.02, 0.1);
  const internal::PlateWrench w = internal::TrackReference(Plate(p), At(p), At(p), kDt, {});
  EXPECT_EQ(w.force_B, Vector3d::Zero());
  EXPECT_EQ(w.torque_B, Vector3d::Zero());
  EXPECT_FALSE(w.saturated);
}

TEST(TrackReferenceTest, SmallErrorsGetTheCriticallyDampedPdForce) {
  const TrackingGains gains;  // 40 rad/s, 30 N
  const double wn = gains.bandwidth, m = 0.5;
  // 1 mm behind a still reference: the spring term, toward the reference.
  const Vector3d p(0.1, 0, 0.1), e(0.001, 0, 0);
  internal::PlateWrench w = internal::TrackReference(Plate(p), At(p + e), At(p + e), kDt, gains);
  EXPECT_TRUE(w.force_B.isApprox(m * wn * wn * e, 1e-12));
  EXPECT_FALSE(w.saturated);
  // At the reference but moving at 2 cm/s: the damper, against the motion.
  const Vector3d v(0, 0.02, 0);
  w = internal::TrackReference(Plate(p, v), At(p), At(p), kDt, gains);
  EXPECT_TRUE(w.force_B.isApprox(-2 * m * wn * v, 1e-12));
  // Moving with a reference that moves the same: nothing to correct.
  w = internal::TrackReference(Plate(p, v), At(p), At(p + v * kDt), kDt, gains);
  EXPECT_LT(w.force_B.norm(), 1e-12);
}

TEST(TrackReferenceTest, ForceAndTorqueAreClampedToTheRobotsLimits) {
  const TrackingGains gains;
  const Vector3d p(0.1, 0, 0.1);
  const Vector3d far(0.0, 0.2, 0.0);  // 20 cm off: 0.5 * 1600 * 0.2 = 160 N demanded
  Isometry3d ref = At(p + far);
  ref.linear() = Eigen::AngleAxisd(1.0, Vector3d::UnitZ()).toRotationMatrix();
  const internal::PlateWrench w = internal::TrackReference(Plate(p), ref, ref, kDt, gains);
  EXPECT_TRUE(w.saturated);
  EXPECT_NEAR(w.force_B.norm(), gains.max_force, 1e-9);
  EXPECT_TRUE(w.force_B.normalized().isApprox(far.normalized(), 1e-12));  // still toward it
  EXPECT_NEAR(w.torque_B.norm(), gains.max_torque, 1e-9);
  EXPECT_GT(w.torque_B.z(), 0);  // turning toward the reference's yaw
}

WallFollower::Gains FollowerGains() {
  WallFollower::Gains g;  // config/replay.yaml's: 5 cm/s seek, 15 cm/s push, 3 N, 3 cm
  return g;
}

TEST(WallFollowerTest, DoesNothingUntilEngaged) {
  WallFollower follower(FollowerGains());
  const BladePlacement p = StraightPlacement(-0.02, 0.07, 0.1, 0, 0.2);
  follower.Regulate(Vector3d(0, -10, 0), kDt);
  EXPECT_FALSE(follower.engaged());
  EXPECT_EQ(follower.offset(), 0);
  EXPECT_TRUE(follower.Apply(p).X_BP.isApprox(p.X_BP, 0));
}

TEST(WallFollowerTest, HoldsTheContactCoordinatePlusTheOffsetAndNothingElse) {
  WallFollower follower(FollowerGains());
  follower.Engage(Vector3d::UnitY(), StraightPlacement(-0.02, 0.12, 0.1, 0, 0.2));
  const BladePlacement later = StraightPlacement(0.01, 0.05, 0.13, 0.2, 0.25);
  const BladePlacement held = follower.Apply(later);
  EXPECT_NEAR(held.X_BP.translation().y(), 0.12, 1e-15);
  EXPECT_EQ(held.X_BP.translation().x(), 0.01);
  EXPECT_EQ(held.X_BP.translation().z(), 0.13);
  EXPECT_TRUE(held.X_BP.linear().isApprox(later.X_BP.linear(), 0));
  EXPECT_EQ(held.extension, 0.25);
}

TEST(WallFollowerTest, SeeksTowardTheWallAtSeekSpeedAndBacksOffAtPushSpeedWithinTheOvertravel) {
  const WallFollower::Gains g = FollowerGains();
  WallFollower follower(g);
  follower.Engage(Vector3d::UnitY(), StraightPlacement(-0.02, 0.12, 0.1, 0, 0.2));
  // No push-back: toward the wall at seek speed (3 N of error at 5/3 cm/s per N).
  follower.Regulate(Vector3d::Zero(), kDt);
  EXPECT_NEAR(follower.offset(), g.seek_speed * kDt, 1e-15);
  for (int k = 0; k < 1000; ++k) follower.Regulate(Vector3d::Zero(), kDt);
  EXPECT_EQ(follower.offset(), g.max_offset);
  // Pushed back hard (40 N along -y): away at the push speed, down to -max_offset.
  const double before = follower.offset();
  follower.Regulate(Vector3d(0, -40, 0), kDt);
  EXPECT_NEAR(follower.offset(), before - g.push_speed * kDt, 1e-15);
  for (int k = 0; k < 1000; ++k) follower.Regulate(Vector3d(0, -40, 0), kDt);
  EXPECT_EQ(follower.offset(), -g.max_offset);
  // Exactly the follow force: the offset stays.
  follower.Regulate(Vector3d(0, -g.follow_force, 0), kDt);
  EXPECT_EQ(follower.offset(), -g.max_offset);
}

TEST(WallFollowerTest, SettlesOnASpringWallPressingItWithTheFollowForce) {
  // A constructed contact: a wall 1 cm beyond the contact coordinate (along
  // -y here), pushing back 500 N/m times the blade's depth into it.
  const WallFollower::Gains g = FollowerGains();
  WallFollower follower(g);
  const Vector3d toward = -Vector3d::UnitY();
  follower.Engage(toward, StraightPlacement(-0.02, -0.11, 0.1, 0, 0.2));
  const double wall = 0.01, stiffness = 500;
  Vector3d f_B = Vector3d::Zero();
  for (int k = 0; k < 2400; ++k) {
    follower.Regulate(f_B, kDt);
    const double depth = std::max(0.0, follower.offset() - wall);
    f_B = -toward * (stiffness * depth);  // the wall pushes back, away from it
  }
  EXPECT_NEAR(follower.offset(), wall + g.follow_force / stiffness, 1e-9);
  EXPECT_NEAR(-f_B.dot(toward), g.follow_force, 1e-6);
  const BladePlacement held = follower.Apply(StraightPlacement(0.05, 0, 0.1, 0, 0.2));
  EXPECT_NEAR(held.X_BP.translation().y(), -0.11 - follower.offset(), 1e-12);
}

}  // namespace
}  // namespace stowsim::validator
