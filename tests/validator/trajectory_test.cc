// The one trajectory builder (validator/trajectory.h): each strategy's
// primitives around its critical pose (DESIGN.md §4), Wall's force-feedback
// tail deeper than the critical pose, ItemPush only in front of it, and the
// placement checks that name the episode.
#include "validator/trajectory.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/pod_geometry.h"
#include "validator/scene_geometry.h"

namespace stowsim::validator {
namespace {

BladeSpec Blade() { return LoadBladeSpec(std::string(STOWSIM_SOURCE_ROOT) + "/assets/blade.urdf"); }

/// An empty default pod with nominal walls, and optionally one box on the floor.
CostGeometry Geometry(bool with_box, double box_x = 0.14, double box_y = 0.0) {
  CostGeometry g;
  const PodGeometry pod;
  for (int f = 0; f < kNumWallFaces; ++f)
    g.walls[f] = pod.NominalWall(static_cast<WallFace>(f), 13);
  g.lip = pod.LipMesh();
  if (with_box) {
    const Eigen::Vector3d c(box_x, box_y, 0.06);
    g.items.push_back(
        BoxMesh(c - Eigen::Vector3d(0.05, 0.04, 0.06), c + Eigen::Vector3d(0.05, 0.04, 0.06)));
  }
  return g;
}

std::vector<Primitive> Primitives(const std::vector<TrajectoryStep>& t) {
  std::vector<Primitive> out;
  for (const TrajectoryStep& s : t) out.push_back(s.primitive);
  return out;
}

TEST(TrajectoryTest, EachStrategyHasThePaperSequenceAndItsCriticalStep) {
  const CostField field(Geometry(true));
  const PodGeometry pod;
  const BladeSpec b = Blade();
  const BladePlacement critical = StraightPlacement(kRootX, -0.07, 0.1, 0, 0.2);
  int step = -1;
  auto t = ExpandTrajectory(Strategy::kDirect, critical, field, pod, b, "e", {}, &step);
  EXPECT_EQ(Primitives(t), (std::vector<Primitive>{Primitive::kApproach, Primitive::kExtendBlade}));
  EXPECT_EQ(step, 1);
  EXPECT_TRUE(t[1].placement.X_BP.isApprox(critical.X_BP, 0));
  // Approach: 5 cm in front of the root, retracted.
  EXPECT_DOUBLE_EQ(t[0].placement.X_BP.translation().x(), kRootX - 0.05);
  EXPECT_EQ(t[0].placement.extension, 0.0);
  t = ExpandTrajectory(Strategy::kCorner, critical, field, pod, b, "e", {}, &step);
  EXPECT_EQ(Primitives(t), (std::vector<Primitive>{Primitive::kApproach, Primitive::kExtendBlade,
                                                   Primitive::kWallSeek, Primitive::kLipSeek}));
  EXPECT_EQ(step, 1);
  // WallSeek toward the nearer (y < 0) wall, LipSeek down to the lip.
  EXPECT_DOUBLE_EQ(t[2].placement.X_BP.translation().y(), -(pod.width / 2 - b.thickness / 2));
  EXPECT_DOUBLE_EQ(t[3].placement.X_BP.translation().z(), pod.lip_height + b.height / 2);
  t = ExpandTrajectory(Strategy::kWall, critical, field, pod, b, "e", {}, &step);
  EXPECT_EQ(Primitives(t).front(), Primitive::kApproach);
  EXPECT_EQ(t[step].primitive, Primitive::kWallSeek);
  EXPECT_EQ(t[step + 1].primitive, Primitive::kFollowWall);
  EXPECT_EQ(t.back().primitive, Primitive::kExtendBlade);
}

TEST(TrajectoryTest, WallEndsAsDeepAsTheItemsNeedNotAtThePredictedExtension) {
  const CostField field(Geometry(true));
  const BladeSpec b = Blade();
  // A shallow Wall critical pose (the lowest-cost Wall lines are short: C_reach is omitted).
  const BladePlacement critical = StraightPlacement(kRootX, 0.06, 0.12, 0, 0.03);
  int step = -1;
  const auto t =
      ExpandTrajectory(Strategy::kWall, critical, field, PodGeometry{}, b, "e", {}, &step);
  const double tip_end = t.back().placement.TipInB().x();
  EXPECT_GT(tip_end, critical.TipInB().x() + 0.05);
  EXPECT_NEAR(tip_end, field.mean_item_x() + 0.03, 1e-9);  // reach_beyond_items past the items
  // Against the nearer side wall (y > 0 here).
  EXPECT_GT(t.back().placement.X_BP.translation().y(), 0.1);
}

TEST(TrajectoryTest, ItemPushOnlyWhenAnItemBlocksTheFrontOfTheWallBand) {
  const BladeSpec b = Blade();
  const PodGeometry pod;
  // A box 1 cm inside the opening, in the band 6 cm off the left wall.
  const CostField blocked(Geometry(true, 0.06, 0.07));
  const CostField clear(Geometry(false));
  const BladePlacement deep = StraightPlacement(kRootX, 0.07, 0.1, 0, 0.2);
  auto t = ExpandTrajectory(Strategy::kWall, deep, blocked, pod, b, "e");
  EXPECT_EQ(t[1].primitive, Primitive::kItemPush);
  EXPECT_DOUBLE_EQ(t[1].placement.extension, 0.06);
  t = ExpandTrajectory(Strategy::kWall, deep, clear, pod, b, "e");
  EXPECT_EQ(t[1].primitive, Primitive::kWallSeek);
  // A critical pose no deeper than the push needs none: its own line is clear.
  t = ExpandTrajectory(Strategy::kWall, StraightPlacement(kRootX, 0.07, 0.1, 0, 0.05), blocked, pod,
                       b, "e");
  EXPECT_EQ(t[1].primitive, Primitive::kWallSeek);
}

TEST(TrajectoryTest, RefusesNonUnitQuaternionNamingTheEpisode) {
  BladePlacement p = StraightPlacement(-0.02, 0, 0.1, 0, 0.2);
  // A quaternion of norm 1.1 turned into a matrix scales it by 1.21.
  p.X_BP.linear() *= 1.21;
  try {
    ExpandTrajectory(Strategy::kDirect, p, CostField(Geometry(false)), PodGeometry{}, Blade(),
                     "episode 4");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("episode 4: placement.X_BP.rotation = |R^T R - I| = 0.464", 0), 0u)
        << what;
    EXPECT_NE(what.find("unit quaternion"), std::string::npos) << what;
  }
}

TEST(TrajectoryTest, RefusesNegativeExtensionNamingTheEpisode) {
  try {
    ExpandTrajectory(Strategy::kWall, StraightPlacement(-0.02, 0, 0.1, 0, -0.05),
                     CostField(Geometry(false)), PodGeometry{}, Blade(), "episode 9");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "episode 9: placement.extension = -0.05, must be >= 0");
  }
}

TEST(TrajectoryTest, UnknownPrimitiveNameNamesContextAndValue) {
  EXPECT_EQ(Parse<Primitive>("WallSeek", "f", "primitive"), Primitive::kWallSeek);
  try {
    Parse<Primitive>("Wiggle", "shard.h5", "episode_3/trajectory/primitive[1]");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "shard.h5: episode_3/trajectory/primitive[1] = Wiggle, must be one of "
                 "Approach, ExtendBlade, WallSeek, LipSeek, FollowWall, ItemPush");
  }
}

}  // namespace
}  // namespace stowsim::validator
