// The production policy: valid executed poses on most default scenes,
// deterministic, and trajectories made of its strategy's primitives.
#include "generator/production_policy.h"

#include <gtest/gtest.h>

#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

std::vector<std::string> Primitives(const ProductionLabel& label) {
  std::vector<std::string> out;
  for (const auto& step : label.trajectory) out.push_back(validator::PrimitiveName(step.primitive));
  return out;
}

TEST(ProductionPolicyTest, ExecutedPoseIsValidOnMostDefaultScenesAndDeterministic) {
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  int valid = 0, scenes = 0;
  std::map<std::string, int> mix;
  double cost = 0;
  for (int seed = 500; seed < 540; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed), again(seed);
    const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng);
    const ProductionLabel repeat = RunProductionPolicy(scene, field, blade, again);
    EXPECT_EQ(Primitives(label), Primitives(repeat));
    EXPECT_DOUBLE_EQ(label.cost, repeat.cost);
    ++scenes;
    valid += label.cost < 1.0;
    cost += label.cost;
    ++mix[validator::StrategyName(label.strategy)];
    // DESIGN.md §4: the primitives and the critical step of each strategy.
    const auto p = Primitives(label);
    switch (label.strategy) {
      case Strategy::kDirect:
        EXPECT_EQ(p, (std::vector<std::string>{"Approach", "ExtendBlade"}));
        EXPECT_EQ(label.critical_step, 1);
        break;
      case Strategy::kCorner:
        EXPECT_EQ(p, (std::vector<std::string>{"Approach", "ExtendBlade", "WallSeek", "LipSeek"}));
        EXPECT_EQ(label.critical_step, 1);
        break;
      case Strategy::kWall:
        EXPECT_EQ(p.front(), "Approach");
        EXPECT_EQ(p.back(), "ExtendBlade");
        EXPECT_EQ(p[label.critical_step], "WallSeek");
        break;
    }
  }
  ::testing::Test::RecordProperty("valid_fraction", std::to_string(double(valid) / scenes));
  ::testing::Test::RecordProperty("mean_cost", std::to_string(cost / scenes));
  std::printf(
      "policy on %d default scenes: valid %d, mean C_total %.2f, Direct %d Corner %d Wall %d\n",
      scenes, valid, cost / scenes, mix["Direct"], mix["Corner"], mix["Wall"]);
  EXPECT_GE(valid, 0.8 * scenes);
}

TEST(ProductionPolicyTest, OptionsAreValidated) {
  EXPECT_EQ(ValidatePolicyOptions(PolicyOptions()), "");
  PolicyOptions o;
  o.noise_roll_deg = -1;
  EXPECT_EQ(ValidatePolicyOptions(o), "noise_roll_deg = -1, must be finite and >= 0");
  o = PolicyOptions();
  o.direct_gap = 0;
  EXPECT_EQ(ValidatePolicyOptions(o), "direct_gap = 0, must be finite and > 0");
}

TEST(ProductionPolicyTest, TrajectoryIsTheOneBuilderForItsCriticalPose) {
  // The production label and the replay of a prediction (ExpandTrajectory)
  // give the identical trajectory for the same critical pose and scene.
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  std::map<Strategy, int> seen;
  for (int seed = 600; seed < 625; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed);
    const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng);
    ++seen[label.strategy];
    int critical_step = -1;
    const std::vector<TrajectoryStep> expanded = validator::ExpandTrajectory(
        label.strategy, label.trajectory[label.critical_step].placement, field, scene.pod, blade,
        "seed " + std::to_string(seed), {}, &critical_step);
    EXPECT_EQ(critical_step, label.critical_step) << "seed " << seed;
    ASSERT_EQ(expanded.size(), label.trajectory.size()) << "seed " << seed;
    for (size_t i = 0; i < expanded.size(); ++i) {
      EXPECT_EQ(expanded[i].primitive, label.trajectory[i].primitive) << "seed " << seed;
      EXPECT_EQ(expanded[i].placement.X_BP.matrix(), label.trajectory[i].placement.X_BP.matrix())
          << "seed " << seed << " step " << i;
      EXPECT_EQ(expanded[i].placement.extension, label.trajectory[i].placement.extension);
    }
  }
  EXPECT_EQ(seen.size(), 3u) << "the seeds cover every strategy";
}

}  // namespace
}  // namespace stowsim::generator
