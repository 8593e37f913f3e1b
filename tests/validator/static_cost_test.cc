// The static cost metric (DESIGN.md §6) on hand-built scenes with known answers.
#include "validator/static_cost.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/pod.h"
#include "tests/validator/testing/cost_scene.h"
#include "tests/validator/testing/meshes.h"

namespace stowsim::validator {
namespace {

using stowsim::testing::NominalPod;
using testing::PodWithBoxes;

constexpr int kLeft = 0, kRight = 1, kBottom = 3, kBack = 4, kItem0 = 5;
// SDFs are exact to 1 mm in the band (static_cost.h), so costs in cm to 0.1.
constexpr double kCostTolerance = 0.1;

BladeSpec Blade() {
  BladeSpec blade;
  blade.height = 0.08;
  blade.thickness = 0.004;
  blade.max_extension = 0.30;
  return blade;
}

TEST(StaticCostTest, MarginsFollowTheStrategy) {
  for (int e = 0; e < 8; ++e) {
    EXPECT_EQ(ElementMargin(e, Strategy::kDirect), 0.01);
    EXPECT_EQ(ElementMargin(e, Strategy::kCorner), 0.01);
    EXPECT_EQ(ElementMargin(e, Strategy::kWall), e == kLeft || e == kRight ? 0.05 : 0.01);
  }
  EXPECT_STREQ(Name(Strategy::kDirect), "Direct");
  EXPECT_STREQ(Name(Strategy::kCorner), "Corner");
  EXPECT_STREQ(Name(Strategy::kWall), "Wall");
}

TEST(StaticCostTest, BladeThroughTheBackWallIsAViolation) {
  const CostField field(PodWithBoxes({}));
  // Root 3 cm outside the opening, tip 2 cm beyond the back wall.
  const BladePlacement p = StraightPlacement(-0.03, 0, 0.12, 0, 0.03 + 0.28 + 0.02);
  const CostBreakdown b = EvaluateCost(field, Blade(), p, Strategy::kDirect);
  ASSERT_EQ(b.elements.size(), 5u);
  EXPECT_EQ(b.elements[kBack].name, "back");
  EXPECT_NEAR(b.elements[kBack].phi, -0.02, 1e-3);
  EXPECT_NEAR(b.elements[kBack].cost, 3.0, kCostTolerance);  // 1 cm margin + 2 cm inside
  EXPECT_TRUE(b.elements[kBack].violation);
  for (int e = 0; e < 4; ++e) EXPECT_EQ(b.elements[e].cost, 0) << b.elements[e].name;
  EXPECT_EQ(b.reach, 0);  // no items
  EXPECT_NEAR(b.total, 3.0, kCostTolerance);
  EXPECT_NEAR(b.tip_x, 0.30, 1e-12);
  EXPECT_TRUE(b.violation);
  EXPECT_FALSE(b.valid);
}

TEST(StaticCostTest, BladeShortOfTheItemsPaysReach) {
  // Two 6 cm cubes on the floor, centroids at x = 0.20; the tip stops at 0.15.
  const CostField field(PodWithBoxes(
      {{{0.20, 0.08, 0.03}, {0.06, 0.06, 0.06}}, {{0.20, -0.08, 0.03}, {0.06, 0.06, 0.06}}}));
  EXPECT_NEAR(field.mean_item_x(), 0.20, 1e-12);
  const BladePlacement p = StraightPlacement(0.02, 0, 0.12, 0, 0.13);
  const CostBreakdown b = EvaluateCost(field, Blade(), p, Strategy::kDirect);
  ASSERT_EQ(b.elements.size(), 7u);
  EXPECT_EQ(b.collision, 0);
  EXPECT_NEAR(b.reach, 5.0, 1e-9);
  EXPECT_NEAR(b.total, 5.0, 1e-9);
  EXPECT_NEAR(b.mean_item_x, 0.20, 1e-12);
  EXPECT_FALSE(b.valid);
  EXPECT_FALSE(b.violation);
}

TEST(StaticCostTest, BladeInAClearGapIsValid) {
  // Boxes at y in [0.015, 0.085] and [-0.085, -0.015]: 1.5 cm each side of the
  // blade's centre plane; the blade spans z in [0.02, 0.10], its tip past both.
  const CostField field(PodWithBoxes(
      {{{0.16, 0.05, 0.05}, {0.12, 0.07, 0.10}}, {{0.16, -0.05, 0.05}, {0.12, 0.07, 0.10}}}));
  const BladePlacement p = StraightPlacement(0.02, 0, 0.06, 0, 0.22);
  const CostBreakdown b = EvaluateCost(field, Blade(), p, Strategy::kDirect);
  EXPECT_NEAR(b.elements[kItem0].phi, 0.015, 1e-3);
  EXPECT_NEAR(b.elements[kItem0 + 1].phi, 0.015, 1e-3);
  EXPECT_NEAR(b.elements[kBottom].phi, 0.02, 1e-3);
  EXPECT_EQ(b.total, 0);
  EXPECT_TRUE(b.valid);
  EXPECT_FALSE(b.violation);
}

TEST(StaticCostTest, WallStrategyWidensSideMarginsAndOmitsReach) {
  // Blade 3 cm from the left wall; one item deep in the bin, past the tip.
  const CostField field(PodWithBoxes({{{0.24, -0.08, 0.03}, {0.06, 0.06, 0.06}}}));
  const BladePlacement p = StraightPlacement(0.02, NominalPod().width / 2 - 0.03, 0.12, 0, 0.15);
  const CostBreakdown direct = EvaluateCost(field, Blade(), p, Strategy::kDirect);
  const CostBreakdown wall = EvaluateCost(field, Blade(), p, Strategy::kWall);
  EXPECT_NEAR(direct.elements[kLeft].phi, 0.03, 1e-3);
  EXPECT_EQ(direct.elements[kLeft].cost, 0);
  EXPECT_NEAR(direct.reach, 7.0, 1e-9);
  EXPECT_NEAR(wall.elements[kLeft].margin, 0.05, 0);
  EXPECT_NEAR(wall.elements[kLeft].cost, 2.0, kCostTolerance);
  EXPECT_EQ(wall.elements[kRight].cost, 0);
  EXPECT_EQ(wall.reach, 0);
  EXPECT_NEAR(wall.total, 2.0, kCostTolerance);
  EXPECT_FALSE(wall.violation);  // 3 cm clear: inside the margin, not through the wall
}

TEST(StaticCostTest, PhiIsTheMinimumOverTheBladeSamples) {
  const CostField field(PodWithBoxes({{{0.15, 0.0, 0.03}, {0.08, 0.08, 0.06}}}));
  // Rolled and tilted down into the box.
  BladePlacement p = StraightPlacement(0.01, 0.02, 0.10, 0.4, 0.2);
  p.X_BP.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * p.X_BP.linear();
  const CostBreakdown b = EvaluateCost(field, Blade(), p, Strategy::kCorner);
  std::vector<double> phi(field.num_elements(), 1e9), at(field.num_elements());
  const std::vector<Eigen::Vector3d> samples = BladeSamples(Blade(), p, 0.005);
  ASSERT_EQ(samples.size(), 3u * 41u);  // 0.2 m at 5 mm, both ends, three profiles
  for (const Eigen::Vector3d& s : samples) {
    for (int e = 0; e < field.num_elements(); ++e) phi[e] = std::min(phi[e], field.Sdf(e, s));
  }
  double collision = 0;
  for (int e = 0; e < field.num_elements(); ++e) {
    EXPECT_EQ(b.elements[e].phi, phi[e]) << b.elements[e].name;
    collision += 100 * std::max(0.0, 0.01 - phi[e]);
  }
  EXPECT_NEAR(b.collision, collision, 1e-9);
  EXPECT_GT(b.elements[kItem0].cost, 1.0);  // it does cut the box
  EXPECT_TRUE(b.elements[kItem0].violation);
}

TEST(StaticCostTest, BreakdownTableNamesEveryElementAndTheVerdict) {
  const CostField field(PodWithBoxes({{{0.20, 0.08, 0.03}, {0.06, 0.06, 0.06}}}));
  const CostBreakdown through =
      EvaluateCost(field, Blade(), StraightPlacement(-0.03, 0, 0.12, 0, 0.33), Strategy::kDirect);
  const std::string text = FormatBreakdown(through, Strategy::kDirect);
  for (const char* word : {"left", "right", "top", "bottom", "back", "item 0", "collision", "reach",
                           "total", "Direct", "INVALID", "VIOLATION", "-20.0"}) {
    EXPECT_NE(text.find(word), std::string::npos) << word << " missing from\n" << text;
  }
  const CostBreakdown clear =
      EvaluateCost(field, Blade(), StraightPlacement(0.02, -0.03, 0.12, 0, 0.22), Strategy::kWall);
  const std::string wall_text = FormatBreakdown(clear, Strategy::kWall);
  EXPECT_NE(wall_text.find("valid"), std::string::npos) << wall_text;
  EXPECT_EQ(wall_text.find("INVALID"), std::string::npos) << wall_text;
  EXPECT_NE(wall_text.find("omitted"), std::string::npos) << wall_text;
}

}  // namespace
}  // namespace stowsim::validator
