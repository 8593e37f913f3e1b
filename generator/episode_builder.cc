#include "generator/episode_builder.h"

#include <ctime>

#include "core/rng.h"
#include "core/share_dir.h"
#include "generator/perceive.h"
#include "io/dataset.h"
#include "sim/scene.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace stowsim::generator {
namespace {

constexpr uint64_t kPolicyStream = 0x706f6c696379ULL;  // "policy"

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Adds the thread CPU time since the last call to `*stage` (when timing).
class StageClock {
 public:
  explicit StageClock(bool on) : on_(on), last_(on ? ThreadCpuSeconds() : 0) {}
  void Charge(double* stage) {
    if (!on_) return;
    const double now = ThreadCpuSeconds();
    *stage += now - last_;
    last_ = now;
  }

 private:
  bool on_;
  double last_;
};

}  // namespace

void EpisodeTimings::Add(const EpisodeTimings& o) {
  scene += o.scene;
  render += o.render;
  cost_field += o.cost_field;
  policy += o.policy;
  affordances += o.affordances;
  perception += o.perception;
  replay += o.replay;
  hash += o.hash;
}

double EpisodeTimings::total() const {
  return scene + render + cost_field + policy + affordances + perception + replay + hash;
}

EpisodeRecipe RecipeFor(const sim::SceneConfig& config, bool perceive, bool replay,
                        const std::string& replay_config_path) {
  EpisodeRecipe recipe;
  recipe.config = &config;
  recipe.policy = PolicyOptionsFor(config.policy, config.file);
  recipe.blade = LoadBladeSpec(BladeUrdfPath());
  recipe.perceive = perceive;
  recipe.replay = replay;
  if (replay) {
    recipe.replay_config = validator::LoadReplayConfig(
        replay_config_path.empty() ? StowsimRoot() + "/config/replay.yaml" : replay_config_path);
  }
  return recipe;
}

uint64_t EpisodeSeed(uint64_t base_seed, uint64_t index) {
  return Rng::DeriveSeed(base_seed, index);
}

io::Episode BuildEpisode(const EpisodeRecipe& recipe, uint64_t index, uint64_t seed,
                         sim::Renderer* renderer, EpisodeTimings* timings) {
  EpisodeTimings unused;
  EpisodeTimings& t = timings != nullptr ? *timings : unused;
  StageClock clock(timings != nullptr);
  const sim::SceneConfig& config = *recipe.config;
  io::Episode ep;
  ep.index = index;
  ep.seed = seed;
  ep.scene = sim::GenerateScene(config, seed);
  clock.Charge(&t.scene);
  const sim::RenderOutput view =
      sim::RenderScene(ep.scene, renderer, config.depth_noise, /*noisy=*/true);
  ep.rgb = view.rgb;
  ep.depth = view.depth;
  ep.mask = view.mask;
  clock.Charge(&t.render);

  const validator::CostField field(validator::CostGeometryFromScene(ep.scene));
  clock.Charge(&t.cost_field);
  // The policy plans on what production sees: the reconstruction of the view.
  io::EpisodePerception perception = ReconstructEpisode(ep);
  clock.Charge(&t.perception);
  const validator::CostField seen = PolicyField(perception, ep.scene.pod);
  clock.Charge(&t.cost_field);
  Rng policy_rng(Rng::DeriveSeed(seed, kPolicyStream));
  const ProductionLabel label =
      RunProductionPolicy(ep.scene, seen, recipe.blade, policy_rng, recipe.policy);
  ep.strategy = label.strategy;
  ep.trajectory = label.trajectory;
  ep.critical_step = label.critical_step;
  // The stored production cost is the metric's on the true meshes, as before.
  ep.production_cost =
      validator::EvaluateCost(field, recipe.blade, ep.critical().placement, ep.strategy).total;
  clock.Charge(&t.policy);
  ep.affordances = EnumerateAffordances(field, recipe.blade, ep.scene.pod.width,
                                        ep.scene.pod.height, recipe.affordances);
  clock.Charge(&t.affordances);
  if (recipe.perceive) {
    SetBladeTarget(recipe.blade, ep.critical().placement, &perception);
    ep.perception = std::move(perception);
  }
  clock.Charge(&t.perception);
  if (recipe.replay) {
    ep.replay = validator::Replay(ep.scene, recipe.blade, ep.trajectory, recipe.replay_config,
                                  "episode " + std::to_string(index));
  }
  clock.Charge(&t.replay);
  ep.content_hash = io::ContentHash(ep);
  clock.Charge(&t.hash);
  return ep;
}

}  // namespace stowsim::generator
