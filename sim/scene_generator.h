#pragma once
/// @file Scene generation: sample a pod and items from a family, settle them, place the camera.

#include <cstdint>
#include <stdexcept>

#include "sim/scene.h"
#include "sim/scene_config.h"

namespace stowsim::sim {

/// Thrown when every attempt of a scene was rejected.
class SceneGenerationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Generates one settled scene of `config` from `seed`. An attempt whose items
/// leave the pod, penetrate a wall or each other by more than
/// config.max_penetration, never come to rest, or whose GCU falls outside
/// config.gcu is rejected and resampled from the next derived seed, up to
/// config.max_attempts; the counts by reason are in Scene::rejections.
/// Deterministic: the same config and seed give a bit-identical scene.
Scene GenerateScene(const SceneConfig& config, uint64_t seed);

}  // namespace stowsim::sim
