// The pose vector of the flow-matching baselines (model/pose_codec.h).
#include "model/pose_codec.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/rng.h"

namespace stowsim::model {
namespace {

BladePlacement RandomPlacement(Rng* rng) {
  BladePlacement p;
  const Eigen::Quaterniond q(rng->Normal(), rng->Normal(), rng->Normal(), rng->Normal());
  p.X_BP.linear() = q.normalized().toRotationMatrix();
  p.X_BP.translation() =
      Eigen::Vector3d(rng->Uniform(-0.05, 0.3), rng->Uniform(-0.15, 0.15), rng->Uniform(0, 0.3));
  p.extension = rng->Uniform(0, 0.3);
  return p;
}

TEST(PoseCodecTest, DecodeInvertsEncode) {
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    const BladePlacement p = RandomPlacement(&rng);
    const PoseVector v = EncodePose(p);
    const BladePlacement q = DecodePose(v.data());
    EXPECT_LT((q.X_BP.matrix() - p.X_BP.matrix()).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_NEAR(q.extension, p.extension, 1e-6);
  }
}

TEST(PoseCodecTest, DecodeGivesARotationAndAValidExtensionForAnyVector) {
  Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    PoseVector v;
    for (float& x : v) x = static_cast<float>(rng.Normal(0, 2));
    const BladePlacement p = DecodePose(v.data());
    const Eigen::Matrix3d r = p.X_BP.linear();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    EXPECT_GE(p.extension, 0.0);
    EXPECT_LE(p.extension, 0.3);
  }
  PoseVector zero{};
  EXPECT_TRUE(DecodePose(zero.data()).X_BP.linear().isIdentity());
}

TEST(PoseCodecTest, MirrorReflectsThePlateInY) {
  Rng rng(3);
  const BladeSpec spec;
  for (int i = 0; i < 20; ++i) {
    const BladePlacement p = RandomPlacement(&rng);
    const BladePlacement m = MirrorPlacementY(p);
    EXPECT_NEAR(m.X_BP.linear().determinant(), 1.0, 1e-9);
    // The plate's corners, mirrored, are the mirrored plate's corners (as a set).
    const TriangleMesh a = PlateMesh(spec, p), b = PlateMesh(spec, m);
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    for (const Eigen::Vector3d& v : a.vertices) {
      const Eigen::Vector3d w(v.x(), -v.y(), v.z());
      double best = 1e9;
      for (const Eigen::Vector3d& u : b.vertices) best = std::min(best, (u - w).norm());
      EXPECT_LT(best, 1e-9);
    }
    const BladePlacement back = MirrorPlacementY(m);
    EXPECT_LT((back.X_BP.matrix() - p.X_BP.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace stowsim::model
