// The replay's plate frame (validator/internal/blade_plate.h): the plate body
// pose S of a placement, its inverse, the tip, and the face samples.
#include "validator/internal/blade_plate.h"

#include <cmath>

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

TEST(BladePlateTest, PlateBodyPoseAndItsInverseRoundTripAndPutTheTipAtTheExtension) {
  const double L = 0.3;
  BladePlacement p = StraightPlacement(-0.02, 0.04, 0.11, 0.3, 0.17);
  p.X_BP.linear() = p.X_BP.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d X_BS = internal::PlateBodyPose(p, L);
  EXPECT_TRUE((X_BS * internal::PlateTipInS(L)).isApprox(p.TipInB(), 1e-12));
  EXPECT_TRUE(X_BS.linear().isApprox(p.X_BP.linear(), 1e-15));  // S parallel to P
  const BladePlacement back = internal::PlacementFromPlateBody(X_BS, p.extension, L);
  EXPECT_TRUE(back.X_BP.isApprox(p.X_BP, 1e-12));
  EXPECT_EQ(back.extension, p.extension);
}

TEST(BladePlateTest, SamplesCoverBothFacesOfTheFullPlateAtMost1cmApart) {
  BladeSpec blade;
  blade.max_extension = 0.3;
  const std::vector<Eigen::Vector3d> samples_S = internal::PlateSamplesInS(blade);
  const int nx = static_cast<int>(std::ceil(0.3 / 0.01)) + 1;
  ASSERT_EQ(samples_S.size(), static_cast<size_t>(6 * nx));
  for (const Eigen::Vector3d& p_SQ : samples_S) {
    EXPECT_NEAR(std::abs(p_SQ.y()), blade.thickness / 2, 1e-15);
    EXPECT_LE(std::abs(p_SQ.z()), blade.height / 2 + 1e-15);
    EXPECT_LE(std::abs(p_SQ.x()), 0.15 + 1e-12);
  }
  EXPECT_NEAR(samples_S.front().x(), -0.15, 1e-15);
  EXPECT_NEAR(samples_S.back().x(), 0.15, 1e-12);
  EXPECT_LE(samples_S[6].x() - samples_S[0].x(), 0.01 + 1e-12);
}

}  // namespace
}  // namespace stowsim::validator
