// The production policy calibrated per family against the paper's production
// (docs/generating.md, Calibration; config/paper_production.yaml): episodes
// built as `generate` builds them (the policy plans on the reconstruction of
// the view), 100 per family on seeds no calibration used. Invariants:
//  - the strategy mix lies within 10 points of the paper's: 55 / 30 / 15 % on
//    default (the July cycles with GCU <= 0.5), 35 / 26 / 39 % on high_clutter
//    (the 222 cycles with GCU > 0.5). The calibration report holds the final
//    set to 5 points on 500 and 300 episodes; 100 scenes carry about +-5 points
//    of sampling error, so this test allows 10;
//  - the executed critical pose violates (penetrates an element of the
//    reconstruction by more than its margin) in at most 5 % of the scenes.
// Labelled slow (a few minutes): CI skips it, the checks run it.
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "generator/episode_builder.h"
#include "generator/perceive.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

struct Mix {
  std::map<validator::Strategy, int> count;
  int violations = 0;
  int scenes = 0;
};

Mix MixOf(const std::string& family, int seeds) {
  const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/" + family + ".yaml");
  const EpisodeRecipe recipe = RecipeFor(config, /*perceive=*/true, /*replay=*/false);
  sim::Renderer renderer(config.intrinsics.width, config.intrinsics.height);
  Mix mix;
  for (int i = 0; i < seeds; ++i) {
    const io::Episode ep = BuildEpisode(recipe, i, EpisodeSeed(7000, i), &renderer);
    const validator::CostField seen(CostGeometryFromPerception(*ep.perception, ep.scene.pod));
    ++mix.count[ep.strategy];
    mix.violations +=
        validator::EvaluateCost(seen, recipe.blade, ep.critical().placement, ep.strategy).violation;
    ++mix.scenes;
  }
  std::printf("%s: Direct %d Corner %d Wall %d, violations %d of %d\n", family.c_str(),
              mix.count[validator::Strategy::kDirect], mix.count[validator::Strategy::kCorner],
              mix.count[validator::Strategy::kWall], mix.violations, mix.scenes);
  return mix;
}

void ExpectWithinTenPoints(Mix& mix, double direct, double corner, double wall) {
  const double n = mix.scenes;
  EXPECT_NEAR(100.0 * mix.count[validator::Strategy::kDirect] / n, direct, 10.0) << "Direct %";
  EXPECT_NEAR(100.0 * mix.count[validator::Strategy::kCorner] / n, corner, 10.0) << "Corner %";
  EXPECT_NEAR(100.0 * mix.count[validator::Strategy::kWall] / n, wall, 10.0) << "Wall %";
}

TEST(PolicyMixSlowTest, HighClutterMixMatchesThePaperAndFewPosesViolate) {
  Mix mix = MixOf("high_clutter", 100);
  ExpectWithinTenPoints(mix, 35, 26, 39);
  EXPECT_LE(mix.violations, 5);
}

TEST(PolicyMixSlowTest, DefaultMixMatchesThePaperAndFewPosesViolate) {
  Mix mix = MixOf("default", 100);
  ExpectWithinTenPoints(mix, 55, 30, 15);
  EXPECT_LE(mix.violations, 5);
}

}  // namespace
}  // namespace stowsim::generator
