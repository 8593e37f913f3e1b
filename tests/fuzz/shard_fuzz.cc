// Fuzz target "shard": a whole dataset shard (an HDF5 file, docs/dataset.md)
// through every reader of io/dataset.h: the summary, the whole episodes, the
// baseline inputs with images and voxels, the voxels, and the dataset index.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/dataset.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      stowsim::fuzz::WriteScratch(stowsim::io::ShardFileName(0, 1), data, size);
  stowsim::fuzz::RefusesOnlyWithInputError(
      "shard", [&] { stowsim::io::OpenDatasets({stowsim::fuzz::ScratchDir()}); });
  stowsim::fuzz::RefusesOnlyWithInputError("shard", [&] { stowsim::io::ReadShardSummary(path); });
  stowsim::fuzz::RefusesOnlyWithInputError("shard", [&] { stowsim::io::ReadShard(path); });
  stowsim::fuzz::RefusesOnlyWithInputError("shard", [&] {
    stowsim::io::ReadShardInputs(path, {true, true});
  });
  stowsim::fuzz::RefusesOnlyWithInputError("shard", [&] { stowsim::io::ReadShardVoxels(path); });
  return 0;
}
