// The production policy calibrated per family (docs/generating.md): on 100
// high_clutter scenes the strategy mix lies within 10 points of the paper's
// high-clutter production mix (35 % Direct, 26 % Corner, 39 % Wall) and the
// executed critical pose is valid (C_total < 1) in at least 60 % of them; on
// 100 default scenes within 10 points of the paper's test-set mix (51 / 29 / 20).
// Labelled slow (about a minute): CI skips it, the checks run it.
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "generator/production_policy.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

struct Mix {
  std::map<Strategy, int> count;
  int valid = 0;
  int scenes = 0;
};

Mix MixOf(const std::string& family, int seeds) {
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/" + family + ".yaml");
  const PolicyOptions options = PolicyOptionsFor(config.policy, config.file);
  const BladeSpec blade = LoadBladeSpec(kRoot + "/assets/blade.urdf");
  Mix mix;
  for (int seed = 0; seed < seeds; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, 7000 + seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed);
    const ProductionLabel label = RunProductionPolicy(scene, field, blade, rng, options);
    ++mix.count[label.strategy];
    mix.valid += label.cost < 1.0;
    ++mix.scenes;
  }
  std::printf("%s: Direct %d Corner %d Wall %d, valid %d of %d\n", family.c_str(),
              mix.count[Strategy::kDirect], mix.count[Strategy::kCorner],
              mix.count[Strategy::kWall], mix.valid, mix.scenes);
  return mix;
}

void ExpectWithinTenPoints(Mix& mix, double direct, double corner, double wall) {
  const double n = mix.scenes;
  EXPECT_NEAR(100.0 * mix.count[Strategy::kDirect] / n, direct, 10.0) << "Direct %";
  EXPECT_NEAR(100.0 * mix.count[Strategy::kCorner] / n, corner, 10.0) << "Corner %";
  EXPECT_NEAR(100.0 * mix.count[Strategy::kWall] / n, wall, 10.0) << "Wall %";
}

TEST(PolicyMixSlowTest, HighClutterMixMatchesThePaperAndMostPosesAreValid) {
  Mix mix = MixOf("high_clutter", 100);
  ExpectWithinTenPoints(mix, 35, 26, 39);
  EXPECT_GE(mix.valid, 60);
}

TEST(PolicyMixSlowTest, DefaultMixMatchesThePaperTestSet) {
  Mix mix = MixOf("default", 100);
  ExpectWithinTenPoints(mix, 51, 29, 20);
  EXPECT_GE(mix.valid, 75);
}

}  // namespace
}  // namespace stowsim::generator
