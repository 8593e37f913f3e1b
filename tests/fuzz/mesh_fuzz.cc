// Fuzz target "mesh": an item mesh (assimp) through io::LoadMesh. The first
// byte picks the file's extension, which picks assimp's importer (OBJ, STL,
// PLY: the formats LoadMesh takes); the rest is the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/mesh/mesh_io.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {"obj", "stl", "ply"};
  const std::string name = std::string("mesh.") + kExtensions[data[0] % 3];
  const std::string path = stowsim::fuzz::WriteScratch(name, data + 1, size - 1);
  stowsim::fuzz::RefusesOnlyWithInputError("mesh", [&] { stowsim::io::LoadMesh(path); });
  return 0;
}
