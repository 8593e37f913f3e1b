#pragma once
/// @file One episode from a scene family and a seed: settle, render, label.

#include <cstdint>

#include "core/blade.h"
#include "generator/affordances.h"
#include "generator/episode.h"
#include "generator/production_policy.h"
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

/// Builds episode `index` from `seed`: generates and settles the scene, renders
/// the (noisy) view with `renderer`, runs the production policy (execution
/// noise from a stream derived from the seed), enumerates the true affordance
/// set against the true meshes, runs perception on the observation alone
/// (when recipe.perceive), replays the production trajectory in physics (when
/// recipe.replay), and sets the content hash. Deterministic.
Episode BuildEpisode(const EpisodeRecipe& recipe, uint64_t index, uint64_t seed,
                     sim::Renderer* renderer);

/// The seed of episode `index` of a dataset with base seed `base_seed`.
uint64_t EpisodeSeed(uint64_t base_seed, uint64_t index);

}  // namespace stowsim::generator
