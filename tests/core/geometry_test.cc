#include "core/geometry.h"

#include <gtest/gtest.h>

namespace stowsim {
namespace {

TEST(GeometryTest, PoseRoundTripKeepsPoseAndPositiveW) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.3, -0.2, 0.9).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  const auto a = PoseToArray(X);
  EXPECT_GE(a[3], 0.0);
  EXPECT_TRUE(PoseFromArray(a).isApprox(X, 1e-12));
}

TEST(GeometryTest, LookAtPointsOpticalAxisAtTarget) {
  const Eigen::Vector3d eye(-0.4, 0.0, 0.2), target(0.15, 0.05, 0.1);
  const Eigen::Isometry3d X_BC = LookAt(eye, target, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d p_C = X_BC.inverse() * target;
  EXPECT_NEAR(p_C.x(), 0.0, 1e-12);
  EXPECT_NEAR(p_C.y(), 0.0, 1e-12);
  EXPECT_GT(p_C.z(), 0.0);
  // Camera y points down: a point above the target has negative y in C.
  EXPECT_LT((X_BC.inverse() * (target + Eigen::Vector3d(0, 0, 0.1))).y(), 0.0);
}

}  // namespace
}  // namespace stowsim
