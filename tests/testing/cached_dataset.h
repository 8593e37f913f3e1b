#pragma once
/// @file Test support: a small generated dataset made once per build tree and
/// shared by the test processes ctest starts (one per TEST). Needs
/// STOWSIM_BINARY_DIR, which stowsim_test defines.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

#include "generator/generate.h"
#include "io/dataset.h"

namespace stowsim::testing {

/// GenerateOptions for `episodes` of the family scenes/<family>.yaml on base
/// seed `seed`, in one shard, on 2 threads (the shards do not depend on it).
inline generator::GenerateOptions FamilyOptions(const std::string& family, uint64_t episodes,
                                                uint64_t seed) {
  generator::GenerateOptions o;
  o.config_path = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml";
  o.episodes = episodes;
  o.shard_count = 1;
  o.threads = 2;
  o.seed = seed;
  return o;
}

/// FamilyOptions for a quick, quiet run into `out_dir`: one thread, no
/// perception, no physics replay, no progress bar.
inline generator::GenerateOptions BareFamilyOptions(const std::string& family, uint64_t episodes,
                                                    uint64_t seed, const std::string& out_dir) {
  generator::GenerateOptions o = FamilyOptions(family, episodes, seed);
  o.threads = 1;
  o.perceive = false;
  o.replay = false;
  o.progress = false;
  o.out_dir = out_dir;
  return o;
}

/// Runs generator::RunGenerate with `options` (its out_dir is set here) into
/// `<build>/test-data/<name>_v<schema>_d<data version>[-noreplay][-noperception]`
/// unless that directory exists, and returns the directory. The data version
/// in the name keeps a cache made before a change of the simulator from being
/// reused. The dataset is made in a private directory and renamed into place:
/// a rename onto a directory another process completed first fails, and ours
/// is dropped. Throws what RunGenerate throws, leaving nothing behind.
inline std::string CachedDataset(const std::string& name, generator::GenerateOptions options) {
  namespace fs = std::filesystem;
  const std::string dir = std::string(STOWSIM_BINARY_DIR) + "/test-data/" + name + "_v" +
                          std::to_string(io::kDatasetSchemaVersion) + "_d" +
                          std::to_string(io::kDataVersion) + (options.replay ? "" : "-noreplay") +
                          (options.perceive ? "" : "-noperception");
  if (fs::exists(dir)) return dir;
  const std::string tmp = dir + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(tmp);
  options.out_dir = tmp;
  options.progress = false;
  try {
    generator::RunGenerate(options);
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, dir, ec);
  if (ec) fs::remove_all(tmp);
  return dir;
}

}  // namespace stowsim::testing
