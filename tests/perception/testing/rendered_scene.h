#pragma once
/// @file Test support: a simulator scene rendered to the Observation that
/// perception works from (the simulator only produces the input here;
/// generator::ObservationOf is the one place a scene becomes an Observation).

#include <cstdint>
#include <string>

#include "generator/perceive.h"
#include "perception/observation.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception::testing {

/// A generated scene and its rendered view.
struct RenderedScene {
  sim::Scene scene;
  sim::RenderOutput view;
};

inline RenderedScene Render(const std::string& family, uint64_t seed, bool noisy) {
  const sim::SceneConfig config =
      sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml");
  RenderedScene out{sim::GenerateScene(config, seed), {}};
  sim::Renderer renderer(out.scene.intrinsics.width, out.scene.intrinsics.height);
  out.view = sim::RenderScene(out.scene, &renderer, config.depth_noise, noisy);
  return out;
}

inline Observation MakeObservation(const sim::Scene& scene, const sim::RenderOutput& view) {
  return generator::ObservationOf(scene, view.depth, view.mask);
}

inline Observation MakeObservation(const RenderedScene& r) {
  return MakeObservation(r.scene, r.view);
}

}  // namespace stowsim::perception::testing
