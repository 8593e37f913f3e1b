// The cost field the production policy plans on (generator::PolicyField: the
// reconstruction's items exact within 2 cm on a coarse grid) gives the costs
// and violations of the reconstruction's full field (validator::CostField with
// its 6 cm band and 8 mm grid) to the metric's contract, on episodes built as
// `generate` builds them; and the policy's bounded scoring (CostTotal) is
// EvaluateCost's total bit for bit on it.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "generator/episode_builder.h"
#include "generator/perceive.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"

namespace stowsim::generator {
namespace {

const std::string kRoot = STOWSIM_SOURCE_ROOT;

TEST(PolicyFieldTest, CostsAreTheFullReconstructionFieldsOnGeneratedEpisodes) {
  int costly = 0, violating = 0, placements = 0;
  for (const std::string family : {"default", "high_clutter"}) {
    const sim::SceneConfig config = sim::LoadSceneConfig(kRoot + "/scenes/" + family + ".yaml");
    const EpisodeRecipe recipe = RecipeFor(config, /*perceive=*/true, /*replay=*/false);
    sim::Renderer renderer(config.intrinsics.width, config.intrinsics.height);
    for (uint64_t i = 0; i < 2; ++i) {
      const io::Episode ep = BuildEpisode(recipe, i, EpisodeSeed(8100, i), &renderer);
      ASSERT_TRUE(ep.perception.has_value());
      const validator::CostField policy = PolicyField(*ep.perception, ep.scene.pod);
      const validator::CostField full(CostGeometryFromPerception(*ep.perception, ep.scene.pod));
      Rng rng(EpisodeSeed(8200, i));
      const double w2 = ep.scene.pod.width / 2;
      for (int n = 0; n < 150; ++n) {
        const BladePlacement p = StraightPlacement(
            kRootX, rng.Uniform(-w2, w2), rng.Uniform(0.05, ep.scene.pod.height - 0.05),
            rng.Uniform(-0.3, 0.3), rng.Uniform(0.05, recipe.blade.max_extension));
        for (const validator::Strategy s :
             {validator::Strategy::kDirect, validator::Strategy::kCorner,
              validator::Strategy::kWall}) {
          const validator::CostBreakdown a = validator::EvaluateCost(full, recipe.blade, p, s);
          const validator::CostBreakdown b = validator::EvaluateCost(policy, recipe.blade, p, s);
          EXPECT_NEAR(a.total, b.total, 0.1) << family << " episode " << i << " placement " << n;
          EXPECT_EQ(a.violation, b.violation) << family << " episode " << i << " placement " << n;
          EXPECT_EQ(validator::CostTotal(policy, recipe.blade, p, s), b.total)
              << family << " episode " << i << " placement " << n;
          costly += a.collision > 0.5;
          violating += a.violation;
          ++placements;
        }
      }
    }
  }
  EXPECT_GT(costly, placements / 10) << "the blades should meet the reconstructed items";
  EXPECT_GT(violating, placements / 20) << "some blades should penetrate them";
}

}  // namespace
}  // namespace stowsim::generator
