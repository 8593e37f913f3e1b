#include "generator/episode_builder.h"

#include "core/rng.h"
#include "generator/dataset.h"
#include "generator/perceive.h"
#include "sim/scene_generator.h"
#include "sim/scene_io.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

constexpr uint64_t kPolicyStream = 0x706f6c696379ULL;  // "policy"

}  // namespace

uint64_t EpisodeSeed(uint64_t base_seed, uint64_t index) {
  return Rng::DeriveSeed(base_seed, index);
}

Episode BuildEpisode(const EpisodeRecipe& recipe, uint64_t index, uint64_t seed,
                     sim::Renderer* renderer) {
  const sim::SceneConfig& config = *recipe.config;
  Episode ep;
  ep.index = index;
  ep.seed = seed;
  ep.scene = sim::GenerateScene(config, seed);
  const sim::RenderOutput view =
      sim::RenderScene(ep.scene, renderer, config.depth_noise, /*noisy=*/true);
  ep.rgb = view.rgb;
  ep.depth = view.depth;
  ep.mask = view.mask;

  const validator::CostField field(validator::CostGeometryFromScene(ep.scene));
  Rng policy_rng(Rng::DeriveSeed(seed, kPolicyStream));
  const ProductionLabel label =
      RunProductionPolicy(ep.scene, field, recipe.blade, policy_rng, recipe.policy);
  ep.strategy = label.strategy;
  ep.trajectory = label.trajectory;
  ep.critical_step = label.critical_step;
  ep.production_cost = label.cost;
  ep.affordances = EnumerateAffordances(field, recipe.blade, ep.scene.pod.width,
                                        ep.scene.pod.height, recipe.affordances);
  if (recipe.perceive) ep.perception = Perceive(ep, recipe.blade);
  if (recipe.replay) {
    ep.replay = validator::Replay(ep.scene, recipe.blade, ep.trajectory, recipe.replay_config,
                                  "episode " + std::to_string(index));
  }
  ep.content_hash = ContentHash(ep);
  return ep;
}

}  // namespace stowsim::generator
