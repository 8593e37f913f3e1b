// The Bullet adapter (sim/bullet_bodies.h): poses cross the Eigen / Bullet
// boundary unchanged in double precision, and the rigid pod frame lies
// outside the pod's interior.

#include "sim/bullet_bodies.h"

#include <gtest/gtest.h>

#include "core/pod_geometry.h"

namespace stowsim::sim {
namespace {

TEST(BulletBodiesTest, PosesRoundTripInDoublePrecision) {
  static_assert(sizeof(btScalar) == sizeof(double), "stowsim links Bullet's float64 build");
  Eigen::Isometry3d X_BA = Eigen::Isometry3d::Identity();
  X_BA.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_BA.translation() = Eigen::Vector3d(0.123456789012, -0.2, 0.3);
  const Eigen::Isometry3d back = ToEigenPose(ToBulletPose(X_BA));
  EXPECT_LT((back.matrix() - X_BA.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::Vector3d p(1e-9, 2.5, -3.25);
  EXPECT_EQ(ToEigen(ToBullet(p)), p);
}

TEST(BulletBodiesTest, ThePodFrameStaysOutOfTheInterior) {
  const PodGeometry pod;
  const std::array<StaticBox, 6> boxes = PodFrameBoxes(pod);
  const Eigen::Vector3d lo(0, -pod.width / 2, 0), hi(pod.depth, pod.width / 2, pod.height);
  for (size_t i = 0; i < boxes.size(); ++i) {
    const StaticBox& b = boxes[i];
    ASSERT_TRUE((b.lo.array() < b.hi.array()).all()) << "box " << i;
    // Overlap with the interior box along every axis would be a penetration.
    const Eigen::Vector3d overlap = b.hi.cwiseMin(hi) - b.lo.cwiseMax(lo);
    EXPECT_LE(overlap.minCoeff(), 1e-12) << "box " << i << " enters the interior";
  }
  // The floor carries the interior: it spans it and its top is z = 0.
  EXPECT_LE(boxes[0].lo.x(), 0);
  EXPECT_GE(boxes[0].hi.x(), pod.depth);
  EXPECT_NEAR(boxes[0].hi.z(), 0, 1e-12);
}

}  // namespace
}  // namespace stowsim::sim
