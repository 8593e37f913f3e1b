// Physics replay (validator/replay.h): tiny scenes built inline in the bin
// frame, default thresholds (config/replay.yaml).
#include "validator/replay.h"

#include <cmath>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::validator {
namespace {

BladeSpec Blade() { return LoadBladeSpec(std::string(STOWSIM_SOURCE_ROOT) + "/assets/blade.urdf"); }

/// An empty default pod with nominal (flat) fabric walls.
sim::Scene EmptyScene() {
  sim::Scene s;
  s.pod = PodGeometry{};  // 0.26 x 0.25 x 0.28
  for (int f = 0; f < kNumWallFaces; ++f)
    s.walls[f] = s.pod.NominalWall(static_cast<WallFace>(f), 13);
  s.lip = s.pod.LipMesh();
  return s;
}

/// A box item of size `size` resting on the floor, centred at (x, y).
void AddBox(sim::Scene* s, double x, double y, const Eigen::Vector3d& size, double mass,
            double friction = 0.6) {
  sim::SceneItem item;
  item.family = "box";
  item.scale = size;
  item.mesh_I = BoxMesh(-size / 2, size / 2);
  item.X_BI = Eigen::Isometry3d::Identity();
  item.X_BI.translation() = Eigen::Vector3d(x, y, size.z() / 2 + 0.0005);
  item.mass = mass;
  item.friction = friction;
  item.volume = size.prod();
  s->items.push_back(item);
}

/// Two boxes either side of a 10 cm gap at y = 0.
sim::Scene GapScene() {
  sim::Scene s = EmptyScene();
  AddBox(&s, 0.12, 0.08, {0.10, 0.06, 0.12}, 0.4);
  AddBox(&s, 0.12, -0.08, {0.10, 0.06, 0.12}, 0.4);
  return s;
}

double Low(const BladeSpec& b, const sim::Scene& s) {
  return s.pod.lip_height + b.height / 2 + 0.01;
}

/// ExpandTrajectory against the scene's true cost field.
std::vector<TrajectoryStep> Expand(Strategy strategy, const BladePlacement& critical,
                                   const sim::Scene& s, const std::string& context) {
  return ExpandTrajectory(strategy, critical, CostField(CostGeometryFromScene(s)), s.pod, Blade(),
                          context);
}

std::vector<TrajectoryStep> Direct(const sim::Scene& s, double y, double extension) {
  return Expand(Strategy::kDirect, StraightPlacement(-0.02, y, Low(Blade(), s), 0, extension), s,
                "test");
}

void ExpectSameMetrics(const ReplayResult& a, const ReplayResult& b) {
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(a.detail, b.detail);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.achieved_extension, b.achieved_extension);
  EXPECT_EQ(a.max_blade_force, b.max_blade_force);
  EXPECT_EQ(a.max_wall_deflection, b.max_wall_deflection);
  ASSERT_EQ(a.items.size(), b.items.size());
  for (size_t i = 0; i < a.items.size(); ++i) {
    EXPECT_EQ(a.items[i].displacement, b.items[i].displacement);
    EXPECT_EQ(a.items[i].tilt, b.items[i].tilt);
    EXPECT_EQ(a.items[i].max_blade_force, b.items[i].max_blade_force);
  }
}

TEST(ReplayTest, ClearGapSucceedsWithNegligibleItemMotion) {
  const sim::Scene s = GapScene();
  const ReplayResult r = Replay(s, Blade(), Direct(s, 0.0, 0.22), ReplayConfig{}, "episode 0");
  EXPECT_TRUE(r.success()) << FormatReplayResult(r);
  EXPECT_TRUE(r.reached_extension);
  EXPECT_NEAR(r.achieved_extension, 0.22, 0.01);
  EXPECT_LT(r.max_item_displacement, 0.002);
  EXPECT_LT(r.max_item_tilt, 0.02);
  EXPECT_EQ(r.items_ejected, 0);
}

TEST(ReplayTest, BackWallIsPushedThroughAndStopsTheBlade) {
  const sim::Scene s = EmptyScene();
  const BladeSpec b = Blade();
  // Full stroke from a root inside the opening: tip commanded 5 cm beyond the back wall.
  const double root_x = s.pod.depth + 0.05 - b.max_extension;
  const ReplayResult r =
      Replay(s, b,
             Expand(Strategy::kDirect,
                    StraightPlacement(root_x, 0.0, Low(b, s), 0, b.max_extension), s, "episode 1"),
             ReplayConfig{}, "episode 1");
  EXPECT_EQ(r.verdict, ReplayVerdict::kBackWallPushThrough) << FormatReplayResult(r);
  EXPECT_TRUE(r.back_push_through);
  EXPECT_FALSE(r.reached_extension);
  // Stopped by the fabric at the force limit: 30 N / 1500 N/m = 2 cm.
  EXPECT_GT(r.max_wall_deflection[static_cast<int>(WallFace::kBack)], 0.012);
  EXPECT_LT(r.max_wall_deflection[static_cast<int>(WallFace::kBack)], 0.03);
}

TEST(ReplayTest, HeavyItemBlocksTheBlade) {
  sim::Scene s = EmptyScene();
  AddBox(&s, 0.12, 0.0, {0.10, 0.10, 0.14}, 20.0, 0.9);
  const ReplayResult r = Replay(s, Blade(), Direct(s, 0.0, 0.22), ReplayConfig{}, "episode 2");
  EXPECT_EQ(r.verdict, ReplayVerdict::kBlocked) << FormatReplayResult(r);
  EXPECT_EQ(r.failed_step, 1);
  EXPECT_FALSE(r.reached_extension);
  EXPECT_LT(r.items[0].displacement, 0.01);
  EXPECT_GT(r.items[0].max_blade_force, 20.0);
}

TEST(ReplayTest, WallSeekStopsWithin5mmOfTheWall) {
  const sim::Scene s = EmptyScene();
  const BladeSpec b = Blade();
  const double w2 = s.pod.width / 2;
  std::vector<TrajectoryStep> t = {
      {Primitive::kApproach, StraightPlacement(-0.07, 0.05, 0.12, 0, 0)},
      {Primitive::kExtendBlade, StraightPlacement(-0.02, 0.05, 0.12, 0, 0.15)},
      {Primitive::kWallSeek, StraightPlacement(-0.02, w2 - b.thickness / 2, 0.12, 0, 0.15)}};
  ReplayFrame last;
  ReplayOptions options;
  options.on_frame = [&](const ReplayFrame& f) { last = f; };
  const ReplayResult r = Replay(s, b, t, ReplayConfig{}, "episode 3", options);
  EXPECT_TRUE(r.success()) << FormatReplayResult(r);
  const double face_y = last.blade.X_BP.translation().y() + b.thickness / 2;
  EXPECT_NEAR(face_y, w2, 0.005);
  EXPECT_GT(r.max_wall_deflection[static_cast<int>(WallFace::kLeft)], 0.0);  // it did touch
  EXPECT_LT(r.max_wall_deflection[static_cast<int>(WallFace::kLeft)], 0.005);
}

TEST(ReplayTest, IdenticalMetricsTwiceAndIndependentOfOrderAndThread) {
  const sim::Scene gap = GapScene();
  sim::Scene heavy = EmptyScene();
  AddBox(&heavy, 0.12, 0.02, {0.10, 0.10, 0.14}, 1.0, 0.5);
  const BladeSpec b = Blade();
  const ReplayConfig c;
  const ReplayResult a1 = Replay(gap, b, Direct(gap, 0.01, 0.2), c, "a");
  const ReplayResult h1 = Replay(heavy, b, Direct(heavy, 0.0, 0.2), c, "h");
  const ReplayResult a2 = Replay(gap, b, Direct(gap, 0.01, 0.2), c, "a");
  ExpectSameMetrics(a1, a2);
  ReplayResult h2;
  std::thread worker([&] { h2 = Replay(heavy, b, Direct(heavy, 0.0, 0.2), c, "h"); });
  const ReplayResult a3 = Replay(gap, b, Direct(gap, 0.01, 0.2), c, "a");
  worker.join();
  ExpectSameMetrics(h1, h2);
  ExpectSameMetrics(a1, a3);
}

TEST(ReplayTest, RefusesNaNPlacementNamingTheEpisode) {
  const sim::Scene s = EmptyScene();
  std::vector<TrajectoryStep> t = Direct(s, 0, 0.2);
  t[1].placement.X_BP.translation().y() = std::nan("");
  try {
    Replay(s, Blade(), t, ReplayConfig{}, "episode 17");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "episode 17 trajectory[1]: placement.X_BP = nan, must be a finite number");
  }
}

TEST(ReplayTest, PoseOutsideThePodIsAFailureNotACrash) {
  const sim::Scene s = GapScene();
  const BladeSpec b = Blade();
  // Far to the side of the pod: out of the workspace.
  const auto far =
      Expand(Strategy::kDirect, StraightPlacement(-0.02, 0.6, 0.1, 0, 0.2), s, "episode 5");
  const ReplayResult r1 = Replay(s, b, far, ReplayConfig{}, "episode 5");
  EXPECT_EQ(r1.verdict, ReplayVerdict::kInsufficientReach) << FormatReplayResult(r1);
  // Beside the pod, pointing in from outside the side wall.
  const auto beside =
      Expand(Strategy::kDirect, StraightPlacement(-0.02, s.pod.width / 2 + 0.03, 0.1, 0, 0.2), s,
             "episode 6");
  const ReplayResult r2 = Replay(s, b, beside, ReplayConfig{}, "episode 6");
  EXPECT_FALSE(r2.success()) << FormatReplayResult(r2);
  // Longer than the blade's stroke.
  const ReplayResult r3 =
      Replay(s, b, Direct(s, 0.0, b.max_extension + 0.1), ReplayConfig{}, "episode 6");
  EXPECT_EQ(r3.verdict, ReplayVerdict::kInsufficientReach) << FormatReplayResult(r3);
  EXPECT_NE(r3.detail.find("stroke"), std::string::npos) << r3.detail;
}

TEST(ReplayTest, CornerTrajectorySeeksWallAndLip) {
  const sim::Scene s = GapScene();
  const BladeSpec b = Blade();
  const double y = -(s.pod.width / 2 - 0.02);
  const auto t =
      Expand(Strategy::kCorner, StraightPlacement(-0.02, y, Low(b, s), 0, 0.2), s, "episode 7");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[2].primitive, Primitive::kWallSeek);
  EXPECT_EQ(t[3].primitive, Primitive::kLipSeek);
  const ReplayResult r = Replay(s, b, t, ReplayConfig{}, "episode 7");
  EXPECT_TRUE(r.success()) << FormatReplayResult(r);
}

TEST(ReplayTest, SettledItemsDoNotCreepWhileTheBladeStaysOutside) {
  // Generated scenes rebuilt in the replay world: after the presettle no item
  // may move while the blade only approaches (issue: p90 creep <= 1 mm; here
  // every scene), and the presettle ends within its bound.
  const sim::SceneConfig config =
      sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
  const ReplayConfig c;
  for (uint64_t seed = 11; seed < 19; ++seed) {
    const sim::Scene s = sim::GenerateScene(config, seed);
    const std::vector<TrajectoryStep> t = {
        {Primitive::kApproach, StraightPlacement(-0.12, 0, 0.12, 0, 0)}};
    const ReplayResult r = Replay(s, Blade(), t, c, "episode 8");
    EXPECT_LT(r.max_item_displacement, 0.001) << "seed " << seed << ": " << FormatReplayResult(r);
    EXPECT_EQ(r.items_ejected, 0);
    EXPECT_GE(r.presettle_time, c.presettle_time - 1e-9);
    EXPECT_LE(r.presettle_time, c.presettle_max_time + 1e-9);
  }
}

TEST(ReplayTest, TheItemThePushedItemTouchesMovesTheOtherDoesNot) {
  // Items are held after the presettle until touched: the blade pushes the
  // light box at y = +8 cm; the box at y = -8 cm, which nothing touches, stays.
  const sim::Scene s = GapScene();
  const ReplayResult r = Replay(s, Blade(), Direct(s, 0.08, 0.25), ReplayConfig{}, "episode 9");
  EXPECT_GT(r.items[0].displacement, 0.01) << FormatReplayResult(r);
  EXPECT_LT(r.items[1].displacement, 1e-6);
}

TEST(ReplayTest, WallPlacementValidOnTheTrueMeshesSucceedsAndEndsDeeper) {
  // One box mid-pod; a shallow Wall line 6 cm off the left wall, valid under
  // the Wall variant of the static cost (5 cm side margins, no reach).
  sim::Scene s = EmptyScene();
  AddBox(&s, 0.14, 0.0, {0.10, 0.08, 0.12}, 0.5);
  const BladeSpec b = Blade();
  const CostField field(CostGeometryFromScene(s));
  const BladePlacement critical =
      StraightPlacement(kRootX, s.pod.width / 2 - 0.06, Low(b, s) + 0.03, 0, 0.04);
  ASSERT_LT(EvaluateCost(field, b, critical, Strategy::kWall).total, 1.0);
  const std::vector<TrajectoryStep> t = Expand(Strategy::kWall, critical, s, "episode 10");
  EXPECT_GT(t.back().placement.extension, critical.extension + 0.1);
  ReplayFrame last;
  ReplayOptions options;
  options.on_frame = [&](const ReplayFrame& f) { last = f; };
  const ReplayResult r = Replay(s, b, t, ReplayConfig{}, "episode 10", options);
  EXPECT_TRUE(r.success()) << FormatReplayResult(r);
  // The blade went past the critical tip, along the wall, pressing it lightly.
  const Eigen::Vector3d tip = last.blade.X_BP * Eigen::Vector3d(last.blade.extension, 0, 0);
  EXPECT_GT(tip.x(), critical.TipInB().x() + 0.1);
  const double left = r.max_wall_deflection[static_cast<int>(WallFace::kLeft)];
  EXPECT_GT(left, 0.0);
  EXPECT_LT(left, ReplayConfig{}.lateral_deflection / 2);
}

TEST(ReplayTest, WallPlacementThroughTheBackWallFailsWithPushThrough) {
  const sim::Scene s = EmptyScene();
  const BladeSpec b = Blade();
  // Root well inside the opening, full stroke: the tip is driven 5 cm beyond the back wall.
  const double root_x = s.pod.depth + 0.05 - b.max_extension;
  const BladePlacement critical =
      StraightPlacement(root_x, s.pod.width / 2 - 0.06, Low(b, s), 0, b.max_extension);
  const ReplayResult r = Replay(s, b, Expand(Strategy::kWall, critical, s, "episode 11"),
                                ReplayConfig{}, "episode 11");
  EXPECT_EQ(r.verdict, ReplayVerdict::kBackWallPushThrough) << FormatReplayResult(r);
  EXPECT_TRUE(r.back_push_through);
}

TEST(ReplayConfigTest, ShippedFileEqualsDefaults) {
  const ReplayConfig c = LoadReplayConfig(std::string(STOWSIM_SOURCE_ROOT) + "/config/replay.yaml");
  const ReplayConfig d;
  EXPECT_DOUBLE_EQ(c.timestep, d.timestep);
  EXPECT_EQ(c.blade_max_force, d.blade_max_force);
  EXPECT_EQ(c.extend_speed, d.extend_speed);
  EXPECT_EQ(c.wall_stiffness, d.wall_stiffness);
  EXPECT_EQ(c.back_push_through, d.back_push_through);
  EXPECT_EQ(c.lateral_deflection, d.lateral_deflection);
  EXPECT_EQ(c.item_damage_force, d.item_damage_force);
  EXPECT_EQ(c.approach_standoff, d.approach_standoff);
  EXPECT_EQ(c.presettle_time, d.presettle_time);
  EXPECT_EQ(c.presettle_max_time, d.presettle_max_time);
  EXPECT_EQ(c.rest_speed, d.rest_speed);
  EXPECT_EQ(c.rest_time, d.rest_time);
  EXPECT_EQ(c.wall_seek_force, d.wall_seek_force);
  EXPECT_EQ(c.follow_force, d.follow_force);
  EXPECT_EQ(c.extend_stop_force, d.extend_stop_force);
  EXPECT_EQ(c.item_back_push_through, d.item_back_push_through);
  EXPECT_EQ(c.item_lateral_deflection, d.item_lateral_deflection);
}

TEST(ReplayConfigTest, BadFieldNamesFileFieldValueAndRule) {
  try {
    ParseReplayConfig("blade:\n  max_force: -3\n", "replay.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "replay.yaml: blade.max_force = -3, must be > 0");
  }
  try {
    ParseReplayConfig("thresholds:\n  backwall: 1\n", "replay.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("replay.yaml: thresholds.backwall"), std::string::npos)
        << e.what();
  }
}

TEST(ReplayConfigTest, CheckAppliesTheYamlRulesToConfigsBuiltInCode) {
  EXPECT_TRUE(CheckReplayConfig(ReplayConfig{}).ok());
  ReplayConfig c;
  c.blade_max_force = -3;
  EXPECT_EQ(CheckReplayConfig(c).Message(), "blade.max_force = -3, must be > 0");
  c = ReplayConfig{};
  c.seek_overtravel = std::nan("");
  EXPECT_EQ(CheckReplayConfig(c).Message(), "seek.overtravel = nan, must be in [0, 0.2]");
  c = ReplayConfig{};
  c.blade_bandwidth = 200;  // above half the 240 Hz step rate
  EXPECT_EQ(CheckReplayConfig(c).Message(), "blade.bandwidth = 200, must be in [0, 120]");
  c = ReplayConfig{};
  c.stall_time = 2 * c.timestep;
  EXPECT_EQ(CheckReplayConfig(c).Message().rfind("blade.stall_time = ", 0), 0u);
  // The YAML reader breaks the same rule with the same words.
  try {
    ParseReplayConfig("blade:\n  bandwidth: 200\n", "replay.yaml");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "replay.yaml: blade.bandwidth = 200, must be in [0, 120]");
  }
}

TEST(ReplayConfigTest, ReplayRefusesAnInvalidConfigBeforeAnyWork) {
  const sim::Scene s = EmptyScene();
  ReplayConfig c;
  c.item_damage_force = 0;
  try {
    Replay(s, Blade(), Direct(s, 0, 0.2), c, "episode 3");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ReplayConfig: thresholds.item_damage_force = 0, must be > 0");
  }
}

}  // namespace
}  // namespace stowsim::validator
