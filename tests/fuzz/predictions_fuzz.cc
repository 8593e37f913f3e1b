// Fuzz target "predictions": a prediction file (an HDF5 file,
// docs/predictions.md) through io::ReadPredictions.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/predictions.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = stowsim::fuzz::WriteScratch("predictions.h5", data, size);
  stowsim::fuzz::RefusesOnlyWithInputError("predictions",
                                           [&] { stowsim::io::ReadPredictions(path); });
  return 0;
}
