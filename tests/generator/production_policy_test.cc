// The production policy: with its deliberate offsets off (direct_lean,
// corner_approach, wall_backoff) its executed poses are valid on most default
// scenes; it is deterministic; its trajectories are made of its strategy's
// primitives; and each offset moves the executed pose as documented.
#include "generator/production_policy.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

/// The default options with the offsets that deliberately raise the cost off.
PolicyOptions Planning() {
  PolicyOptions o;
  o.direct_lean = 0;
  o.corner_approach = 0;
  o.wall_backoff = 0;
  return o;
}

/// No execution noise: the executed pose is the chosen one.
PolicyOptions Noiseless(PolicyOptions o) {
  o.noise_lateral = o.noise_height = o.noise_roll_deg = o.noise_extension = 0;
  return o;
}

const BladePlacement& Critical(const ProductionLabel& label) {
  return label.trajectory[label.critical_step].placement;
}

std::vector<std::string> Primitives(const ProductionLabel& label) {
  std::vector<std::string> out;
  for (const auto& step : label.trajectory) out.push_back(Name(step.primitive));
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
    const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng, Planning());
    const ProductionLabel repeat = RunProductionPolicy(scene, field, blade, again, Planning());
    EXPECT_EQ(Primitives(label), Primitives(repeat));
    EXPECT_DOUBLE_EQ(label.cost, repeat.cost);
    ++scenes;
    valid += label.cost < 1.0;
    cost += label.cost;
    ++mix[Name(label.strategy)];
    // DESIGN.md §4: the primitives and the critical step of each strategy.
    const auto p = Primitives(label);
    switch (label.strategy) {
      case validator::Strategy::kDirect:
        EXPECT_EQ(p, (std::vector<std::string>{"Approach", "ExtendBlade"}));
        EXPECT_EQ(label.critical_step, 1);
        break;
      case validator::Strategy::kCorner:
        EXPECT_EQ(p, (std::vector<std::string>{"Approach", "ExtendBlade", "WallSeek", "LipSeek"}));
        EXPECT_EQ(label.critical_step, 1);
        break;
      case validator::Strategy::kWall:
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

TEST(ProductionPolicyTest, OffsetsMoveTheExecutedPoseAsDocumented) {
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  std::map<validator::Strategy, int> checked;
  for (int seed = 500; seed < 540; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    PolicyOptions plain = Noiseless(Planning()), moved = plain;
    moved.direct_lean = 0.02;
    moved.corner_approach = 0.006;
    moved.wall_backoff = 0.03;
    Rng a(seed), b(seed);
    const ProductionLabel before = RunProductionPolicy(scene, field, blade, a, plain);
    const ProductionLabel after = RunProductionPolicy(scene, field, blade, b, moved);
    ASSERT_EQ(before.strategy, after.strategy) << "seed " << seed << ": the choice is unchanged";
    const Eigen::Vector3d p0 = Critical(before).X_BP.translation();
    const Eigen::Vector3d p1 = Critical(after).X_BP.translation();
    switch (before.strategy) {
      case validator::Strategy::kDirect: {
        // Sideways by the lean (the run is at least direct_gap = 8 cm wide),
        // or not at all when no item ends the run.
        const double shift = std::abs(p1.y() - p0.y());
        EXPECT_TRUE(std::abs(shift - 0.02) < 1e-9 || shift < 1e-12) << "seed " << seed;
        EXPECT_NEAR(p1.z(), p0.z(), 1e-12);
        if (shift < 1e-12) continue;  // counted only when it moved
        break;
      }
      case validator::Strategy::kCorner: {
        // Towards its wall and down towards the lip, by the approach or until
        // the plate touches the wall or the lip.
        const double wall = scene.pod.width / 2 - blade.thickness / 2;
        EXPECT_NEAR(std::abs(p1.y()), std::min(std::abs(p0.y()) + 0.006, wall), 1e-9)
            << "seed " << seed;
        EXPECT_NEAR(p1.z(), std::max(p0.z() - 0.006, scene.pod.lip_height + blade.height / 2),
                    1e-9);
        break;
      }
      case validator::Strategy::kWall:
        // The entry stops 3 cm shorter, never below wall_min_extension (on
        // the same line: a shorter entry may win a tie on another).
        if ((p1 - p0).norm() > 1e-12) continue;
        EXPECT_NEAR(Critical(after).extension,
                    std::max(Critical(before).extension - 0.03, plain.wall_min_extension), 1e-9)
            << "seed " << seed;
        break;
    }
    ++checked[before.strategy];
  }
  EXPECT_EQ(checked.size(), 3u) << "the seeds cover every strategy";
}

TEST(ProductionPolicyTest, OptionsAreValidated) {
  EXPECT_TRUE(CheckPolicyOptions(PolicyOptions()).ok());
  PolicyOptions o;
  o.noise_roll_deg = -1;
  EXPECT_EQ(CheckPolicyOptions(o).Message(), "noise_roll_deg = -1, must be finite and >= 0");
  o = PolicyOptions();
  o.direct_gap = 0;
  EXPECT_EQ(CheckPolicyOptions(o).Message(), "direct_gap = 0, must be finite and > 0");
  o = PolicyOptions();
  o.corner_approach = -0.01;
  EXPECT_EQ(CheckPolicyOptions(o).Message(), "corner_approach = -0.01, must be finite and >= 0");
  o = PolicyOptions();
  o.wall_offset = 0.2;
  EXPECT_EQ(CheckPolicyOptions(o).Message(), "wall_offset = 0.2, must be in [0.01, 0.15]");
}

TEST(ProductionPolicyTest, WallLinesLieAtTheirOffsetFromTheSideWall) {
  // Without noise the Wall entry's plate centre lies wall_offset, or 1 or 2 cm
  // more, inside a side wall's nominal plane.
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  int walls = 0;
  for (int seed = 500; seed < 540; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    for (const double offset : {0.055, 0.04}) {
      PolicyOptions o = Noiseless(Planning());
      o.wall_offset = offset;
      Rng rng(seed);
      const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng, o);
      if (label.strategy != validator::Strategy::kWall) continue;
      const double inside = scene.pod.width / 2 - std::abs(Critical(label).X_BP.translation().y());
      const double step = (inside - offset) / 0.01;
      EXPECT_NEAR(step, std::round(step), 1e-6) << "seed " << seed << " offset " << offset;
      EXPECT_GE(std::round(step), 0) << "seed " << seed << " offset " << offset;
      EXPECT_LE(std::round(step), 2) << "seed " << seed << " offset " << offset;
      ++walls;
    }
  }
  EXPECT_GE(walls, 4) << "the seeds should choose Wall";
}

TEST(ProductionPolicyTest, TrajectoryIsTheOneBuilderForItsCriticalPose) {
  // The production label and the replay of a prediction (ExpandTrajectory)
  // give the identical trajectory for the same critical pose and scene.
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  std::map<validator::Strategy, int> seen;
  for (int seed = 600; seed < 625; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed);
    const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng);
    ++seen[label.strategy];
    int critical_step = -1;
    const std::vector<validator::TrajectoryStep> expanded = validator::ExpandTrajectory(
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
