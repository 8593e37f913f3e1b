#pragma once
/// @file One episode from a scene family and a seed: settle, render, label.
///
/// Tested in tests/generator/policy_field_test.cc, through generate in generate_test.cc, and
/// policy_mix_slow_test.cc (label slow).

#include <cstdint>
#include <string>

#include "core/blade.h"
#include "generator/affordances.h"
#include "generator/production_policy.h"
#include "io/episode.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"
#include "validator/replay.h"

namespace stowsim::generator {

struct EpisodeRecipe {
  const sim::SceneConfig* config = nullptr;
  BladeSpec blade;
  PolicyOptions policy;
  AffordanceOptions affordances;
  bool perceive = true;  ///< also reconstruct from the observation and voxelize (perception/)
  bool replay = true;    ///< also replay the production trajectory in physics (validator/replay.h;
                         ///< stored in the shard's replay/ group)
  validator::ReplayConfig replay_config;
};

/// What `stowsim generate` builds episodes of `config` with: the config's
/// production policy, the shipped blade (assets/blade.urdf), and the replay
/// config at `replay_config_path` (empty: config/replay.yaml of the stowsim
/// tree; read only when `replay`). `config` must outlive the recipe.
EpisodeRecipe RecipeFor(const sim::SceneConfig& config, bool perceive, bool replay,
                        const std::string& replay_config_path = "");

/// Thread CPU seconds spent in each stage of BuildEpisode (bench/generator_bench's
/// per-stage split). `Add` sums another episode's.
struct EpisodeTimings {
  double scene = 0;        ///< generate and settle the scene
  double render = 0;       ///< render the view and apply the sensor noise
  double cost_field = 0;   ///< SDF fields of the true meshes
  double policy = 0;       ///< the production policy
  double affordances = 0;  ///< the true affordance set and its modes
  double perception = 0;   ///< reconstruction and voxels from the view
  double replay = 0;       ///< physics replay of the production trajectory
  double hash = 0;         ///< content hash
  void Add(const EpisodeTimings& o);
  double total() const;
};

/// Builds episode `index` from `seed`: generates and settles the scene, renders
/// the (noisy) view with `renderer`, runs the production policy (execution
/// noise from a stream derived from the seed), enumerates the true affordance
/// set against the true meshes, runs perception on the observation alone
/// (when recipe.perceive), replays the production trajectory in physics (when
/// recipe.replay), and sets the content hash. Deterministic. `timings`, when
/// given, receives each stage's thread CPU time.
io::Episode BuildEpisode(const EpisodeRecipe& recipe, uint64_t index, uint64_t seed,
                         sim::Renderer* renderer, EpisodeTimings* timings = nullptr);

/// The seed of episode `index` of a dataset with base seed `base_seed`.
uint64_t EpisodeSeed(uint64_t base_seed, uint64_t index);

}  // namespace stowsim::generator
