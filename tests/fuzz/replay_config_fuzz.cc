// Fuzz target "replay_config": the replay YAML (config/replay.yaml, read by
// `replay`, `evaluate --replay-config` and `generate`) through
// validator::ParseReplayConfig.
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_target.h"
#include "validator/replay.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = stowsim::fuzz::AsText(data, size);
  stowsim::fuzz::RefusesOnlyWithInputError(
      "replay_config", [&] { stowsim::validator::ParseReplayConfig(text, "fuzz.yaml"); });
  return 0;
}
