// The replay's fabric-wall model (validator/internal/fabric_wall.h) on the
// default pod with flat (nominal) walls: penetration of points, the walls'
// spring on a plate (zero outside, growing with depth, pushing it back), and
// the items' bulge.
#include "validator/internal/fabric_wall.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "validator/internal/blade_plate.h"

namespace stowsim::validator {
namespace {

using Eigen::Vector3d;
using internal::FabricWall;

sim::Scene FlatWallScene(int nodes = 13) {
  sim::Scene s;
  s.pod = PodGeometry{};  // 0.26 x 0.25 x 0.28
  for (int f = 0; f < kNumWallFaces; ++f)
    s.walls[f] = s.pod.NominalWall(static_cast<WallFace>(f), nodes);
  return s;
}

const FabricWall& Wall(const std::vector<FabricWall>& walls, WallFace face) {
  for (const FabricWall& w : walls)
    if (w.face == face) return w;
  ADD_FAILURE() << "no " << Name(face) << " wall";
  return walls.front();
}

TEST(FabricWallTest, EveryFaceButTheRigidBottomIsAFabricWall) {
  const std::vector<FabricWall> walls = internal::FabricWallsFromScene(FlatWallScene());
  ASSERT_EQ(walls.size(), 4u);
  for (const FabricWall& w : walls) EXPECT_NE(w.face, WallFace::kBottom);
  EXPECT_EQ(Wall(walls, WallFace::kBack).rim, 0.0);
  EXPECT_EQ(Wall(walls, WallFace::kLeft).rim, internal::kRimDepth);
}

TEST(FabricWallTest, AFaceWhoseMeshIsNotASquareGridIsLeftOut) {
  sim::Scene s = FlatWallScene();
  s.walls[static_cast<int>(WallFace::kTop)].vertices.pop_back();
  const std::vector<FabricWall> walls = internal::FabricWallsFromScene(s);
  ASSERT_EQ(walls.size(), 3u);
  for (const FabricWall& w : walls) EXPECT_NE(w.face, WallFace::kTop);
}

TEST(FabricWallTest, PenetrationIsTheDepthBeyondTheSurfaceOverTheFaceOnly) {
  const sim::Scene s = FlatWallScene();
  const std::vector<FabricWall> walls = internal::FabricWallsFromScene(s);
  const FabricWall& back = Wall(walls, WallFace::kBack);
  const double depth = s.pod.depth;
  EXPECT_NEAR(back.Penetration(Vector3d(depth + 0.01, 0.02, 0.1)), 0.01, 1e-12);
  EXPECT_NEAR(back.Penetration(Vector3d(depth - 0.03, 0.02, 0.1)), -0.03, 1e-12);
  // Beside the face (past its side edge): not over it.
  EXPECT_EQ(back.Penetration(Vector3d(depth + 0.01, s.pod.width, 0.1)),
            -std::numeric_limits<double>::infinity());
  // A side wall goes on kRimDepth in front of the opening (its rim), no farther.
  const FabricWall& left = Wall(walls, WallFace::kLeft);
  const double y = s.pod.width / 2 + 0.005;
  EXPECT_NEAR(left.Penetration(Vector3d(-0.01, y, 0.1)), 0.005, 1e-12);
  EXPECT_EQ(left.Penetration(Vector3d(-internal::kRimDepth - 0.005, y, 0.1)),
            -std::numeric_limits<double>::infinity());
}

TEST(FabricWallTest, ASettledBulgeMovesTheSurfaceOut) {
  sim::Scene s = FlatWallScene();
  // The whole back wall settled 4 mm outward.
  for (Vector3d& v : s.walls[static_cast<int>(WallFace::kBack)].vertices) v.x() += 0.004;
  const std::vector<FabricWall> walls = internal::FabricWallsFromScene(s);
  const FabricWall& back = Wall(walls, WallFace::kBack);
  EXPECT_NEAR(back.Penetration(Vector3d(s.pod.depth + 0.01, -0.03, 0.15)), 0.006, 1e-12);
}

/// A blade with its plate reaching `beyond` (m) past the back wall, centred in y and z.
internal::WallPress PressBack(const sim::Scene& s, const std::vector<FabricWall>& walls,
                              double beyond, double stiffness = 1500) {
  const BladeSpec blade;
  const BladePlacement p = StraightPlacement(s.pod.depth + beyond - blade.max_extension, 0, 0.12, 0,
                                             blade.max_extension);
  return internal::PressPlateIntoWalls(walls, internal::PlateSamplesInS(blade),
                                       internal::PlateBodyPose(p, blade.max_extension), stiffness);
}

TEST(FabricWallTest, NoForceWhereThePlateTouchesNoWall) {
  const sim::Scene s = FlatWallScene();
  const internal::WallPress press = PressBack(s, internal::FabricWallsFromScene(s), -0.05);
  EXPECT_EQ(press.force_B, Vector3d::Zero());
  EXPECT_EQ(press.torque_B, Vector3d::Zero());
  for (const double d : press.penetration) EXPECT_EQ(d, 0);
}

TEST(FabricWallTest, ForcePushesThePlateBackAndGrowsWithDepth) {
  const sim::Scene s = FlatWallScene();
  const std::vector<FabricWall> walls = internal::FabricWallsFromScene(s);
  double last = 0;
  for (double beyond = 0.001; beyond <= 0.03; beyond += 0.001) {
    const internal::WallPress press = PressBack(s, walls, beyond);
    const double back = press.penetration[static_cast<int>(WallFace::kBack)];
    EXPECT_NEAR(back, beyond, 1e-12);
    // Along the back wall's inward normal, spring law, no turning (the
    // penetrating samples are centred on the plate's axis).
    EXPECT_NEAR(press.force_B.x(), -1500 * back, 1e-9);
    EXPECT_NEAR(press.force_B.y(), 0, 1e-12);
    EXPECT_NEAR(press.force_B.z(), 0, 1e-12);
    EXPECT_NEAR(press.torque_B.norm(), 0, 1e-9);
    EXPECT_GT(press.force_B.norm(), last) << beyond;
    last = press.force_B.norm();
  }
}

TEST(FabricWallTest, ATipInTheSideWallIsTurnedAwayFromIt) {
  const sim::Scene s = FlatWallScene();
  const BladeSpec blade;
  // Yawed toward the left wall (+y) so that only the tip end goes into it.
  BladePlacement p = StraightPlacement(-0.02, 0.05, 0.12, 0, 0.25);
  p.X_BP.linear() = Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  const internal::WallPress press = internal::PressPlateIntoWalls(
      internal::FabricWallsFromScene(s), internal::PlateSamplesInS(blade),
      internal::PlateBodyPose(p, blade.max_extension), 1500);
  EXPECT_GT(press.penetration[static_cast<int>(WallFace::kLeft)], 0);
  EXPECT_LT(press.force_B.y(), 0);   // pushed back toward -y
  EXPECT_LT(press.torque_B.z(), 0);  // yawed back, tip away from +y
}

TEST(ItemWallLoadTest, BulgeIsTheLoadAboveRestBoundedByThePushOverTheStiffness) {
  internal::ItemWallLoad loads(1.0 / 240);
  const int back = static_cast<int>(WallFace::kBack);
  loads.Update(back, 5.0, /*first_step=*/true);
  EXPECT_EQ(loads.Bulge(back, 100, 250), 0);  // no baseline yet
  loads.SetBaseline();
  EXPECT_EQ(loads.Bulge(back, 100, 250), 0);  // at rest
  // A sudden 20 N more: the ~50 ms mean follows it.
  double last = 0;
  for (int k = 0; k < 240; ++k) {
    loads.Update(back, 25.0, false);
    const double bulge = loads.Bulge(back, 100, 250);
    EXPECT_GE(bulge, last);
    last = bulge;
  }
  EXPECT_NEAR(last, 20.0 / 250, 1e-6);
  // Never more than the blade pushes the items with.
  EXPECT_NEAR(loads.Bulge(back, 4.0, 250), 4.0 / 250, 1e-12);
  // Less load than at rest is no bulge.
  for (int k = 0; k < 240; ++k) loads.Update(back, 1.0, false);
  EXPECT_EQ(loads.Bulge(back, 100, 250), 0);
}

}  // namespace
}  // namespace stowsim::validator
