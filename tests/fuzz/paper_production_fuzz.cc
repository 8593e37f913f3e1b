// Fuzz target "paper_production": the paper's production statistics that
// `stowsim calibrate` holds datasets against (config/paper_production.yaml)
// through eval::ParsePaperProduction.
#include <cstddef>
#include <cstdint>
#include <string>

#include "eval/paper_production.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = stowsim::fuzz::AsText(data, size);
  stowsim::fuzz::RefusesOnlyWithInputError(
      "paper_production", [&] { stowsim::eval::ParsePaperProduction(text, "fuzz.yaml"); });
  return 0;
}
