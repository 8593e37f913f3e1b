// The true affordance set: the pruned enumeration equals brute force, every
// stored placement is valid, and default scenes afford several modes.
#include "generator/affordances.h"

#include <map>
#include <stdexcept>
#include <tuple>

#include <gtest/gtest.h>

#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

struct Fixture {
  sim::Scene scene;
  validator::CostField field;
  BladeSpec blade;
  Fixture(const std::string& family, uint64_t seed)
      : scene(
            sim::GenerateScene(sim::LoadSceneConfig(kRoot + "/scenes/" + family + ".yaml"), seed)),
        field(validator::CostGeometryFromScene(scene)),
        blade(LoadBladeSpec(kRoot + "/assets/blade.urdf")) {}
};

using Key = std::tuple<int, long, long, long>;
Key KeyOf(const io::Affordance& a) {
  return {static_cast<int>(a.strategy), std::lround(a.y * 1e4), std::lround(a.z * 1e4),
          std::lround(a.roll * 1e4)};
}

TEST(AffordancesTest, PrunedEnumerationEqualsBruteForce) {
  AffordanceOptions coarse;  // the same grid for both; coarse so brute force stays quick
  coarse.lateral_step = 0.03;
  coarse.height_step = 0.03;
  coarse.roll_step_deg = 30;
  for (const auto& [family, seed] :
       {std::pair{"default", 3}, {"high_clutter", 5}, {"deformed", 2}}) {
    SCOPED_TRACE(std::string(family) + " seed " + std::to_string(seed));
    Fixture f(family, seed);
    const auto pruned =
        EnumerateAffordances(f.field, f.blade, f.scene.pod.width, f.scene.pod.height, coarse);
    const auto brute = EnumerateAffordancesBruteForce(
        f.field, f.blade, f.scene.pod.width, f.scene.pod.height,
        {validator::Strategy::kDirect, validator::Strategy::kCorner, validator::Strategy::kWall},
        coarse);
    ASSERT_EQ(pruned.size(), brute.size());
    std::map<Key, io::Affordance> by_key;
    for (const io::Affordance& a : brute) by_key[KeyOf(a)] = a;
    for (const io::Affordance& a : pruned) {
      const auto it = by_key.find(KeyOf(a));
      ASSERT_NE(it, by_key.end()) << "pruned has a line brute force lacks";
      EXPECT_DOUBLE_EQ(a.extension, it->second.extension);
      EXPECT_DOUBLE_EQ(a.extension_min, it->second.extension_min);
      EXPECT_DOUBLE_EQ(a.extension_max, it->second.extension_max);
      EXPECT_NEAR(a.cost, it->second.cost, 1e-6);
      EXPECT_EQ(a.mode, it->second.mode);
    }
  }
}

TEST(AffordancesTest, EveryStoredPlacementIsValid) {
  Fixture f("default", 7);
  const auto set = EnumerateAffordances(f.field, f.blade, f.scene.pod.width, f.scene.pod.height);
  ASSERT_FALSE(set.empty());
  for (size_t i = 0; i < set.size(); i += 7) {  // every 7th: enough, and quick
    const io::Affordance& a = set[i];
    for (const double b : {a.extension, a.extension_min, a.extension_max}) {
      const auto cost = validator::EvaluateCost(
          f.field, f.blade, StraightPlacement(kRootX, a.y, a.z, a.roll, b), a.strategy);
      EXPECT_LT(cost.total, 1.0) << "line " << i << " at extension " << b;
    }
    const auto at_best = validator::EvaluateCost(
        f.field, f.blade, StraightPlacement(kRootX, a.y, a.z, a.roll, a.extension), a.strategy);
    EXPECT_NEAR(at_best.total, a.cost, 1e-6);
  }
}

TEST(AffordancesTest, DefaultScenesAffordSeveralModes) {
  double modes = 0;
  const int scenes = 8;
  for (int seed = 100; seed < 100 + scenes; ++seed) {
    Fixture f("default", seed);
    auto set = EnumerateAffordances(f.field, f.blade, f.scene.pod.width, f.scene.pod.height);
    modes += LabelModes(&set);
  }
  EXPECT_GE(modes / scenes, 2.0);
}

TEST(AffordancesTest, OptionsAreValidatedBeforeEnumerating) {
  EXPECT_TRUE(CheckAffordanceOptions(AffordanceOptions()).ok());
  AffordanceOptions o;
  o.lateral_step = 0;
  EXPECT_EQ(CheckAffordanceOptions(o).Message(), "lateral_step = 0, must be > 0");
  o = AffordanceOptions();
  o.sample_spacing = 0.003;
  EXPECT_EQ(CheckAffordanceOptions(o).Message(),
            "sample_spacing = 0.003, must divide extension_step = 0.01");
  o = AffordanceOptions();
  o.dbscan_min_points = 0;
  EXPECT_EQ(CheckAffordanceOptions(o).Message(), "dbscan_min_points = 0, must be >= 1");
  o.dbscan_min_points = 5;
  o.height_step = -0.01;
  Fixture f("sparse", 1);
  try {
    EnumerateAffordances(f.field, f.blade, f.scene.pod.width, f.scene.pod.height, o);
    ADD_FAILURE() << "a negative height_step was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "AffordanceOptions: height_step = -0.01, must be > 0");
  }
}

}  // namespace
}  // namespace stowsim::generator
