// Fuzz target "scene_config": a scene-family YAML (docs/generating.md)
// through sim::ParseSceneConfig, its relative paths resolved against scenes/
// as the shipped families' are (so that their item meshes load).
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/scene_config.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = stowsim::fuzz::AsText(data, size);
  stowsim::fuzz::RefusesOnlyWithInputError("scene_config", [&] {
    stowsim::sim::ParseSceneConfig(text, "fuzz.yaml", std::string(STOWSIM_SOURCE_ROOT) + "/scenes");
  });
  return 0;
}
