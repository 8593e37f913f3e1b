// Fuzz target "depth_npy": a depth.npy of an RGB-D view folder
// (docs/predictions.md, "Your own images") through io::ReadDepthNpy.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/rgbd_view.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = stowsim::fuzz::WriteScratch("depth.npy", data, size);
  stowsim::fuzz::RefusesOnlyWithInputError("depth_npy", [&] { stowsim::io::ReadDepthNpy(path); });
  return 0;
}
