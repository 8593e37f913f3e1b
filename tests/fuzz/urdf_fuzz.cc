// Fuzz target "urdf": a URDF file (assets/blade.urdf, assets/pod.urdf;
// urdfdom) through both of its readers, the blade's and the pod's.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/blade.h"
#include "sim/pod.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = stowsim::fuzz::WriteScratch("fuzz.urdf", data, size);
  stowsim::fuzz::RefusesOnlyWithInputError("urdf", [&] { stowsim::LoadBladeSpec(path); });
  stowsim::fuzz::RefusesOnlyWithInputError("urdf", [&] { stowsim::sim::LoadPodDescription(path); });
  return 0;
}
