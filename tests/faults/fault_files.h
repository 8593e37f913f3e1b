#pragma once
/// @file Test support for the fault tests (tests/faults/): the kill points of
/// a writer, the files it left, and which of them look incomplete.

#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/output_lock.h"
#include "core/rng.h"

namespace stowsim::testing {

/// A temporary of the atomic writers, or a lock file: what looks incomplete.
inline bool LooksIncomplete(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  return name.rfind(".tmp-", 0) == 0 || name == kOutputLockName ||
         (name.size() > 5 && name.compare(name.size() - 5, 5, ".lock") == 0);
}

/// Every file below `dir`, relative to it, sorted ({} when `dir` is missing).
inline std::vector<std::string> FilesBelow(const std::string& dir) {
  std::vector<std::string> files;
  if (!std::filesystem::exists(dir)) return files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (!entry.is_directory()) {
      files.push_back(std::filesystem::relative(entry.path(), dir).string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// `wanted` distinct kill points in [1, calls] drawn with a seed of the
/// writer's `name` (every call when there are fewer).
inline std::set<long long> KillPoints(const std::string& name, long long wanted, long long calls) {
  Rng rng(std::hash<std::string>{}(name)&0xffffffffu);
  std::set<long long> points;
  while (static_cast<long long>(points.size()) < std::min(wanted, calls)) {
    points.insert(rng.UniformInt(1, calls));
  }
  return points;
}

/// Checks that every file below `out` that does not look incomplete is
/// `same`(out/file, dir/file) for one of `dirs` (the uninterrupted runs'
/// outputs); returns how many looked incomplete.
inline int ExpectOnlyFilesOf(
    const std::string& out, const std::vector<std::string>& dirs,
    const std::function<bool(const std::string&, const std::string&)>& same) {
  int incomplete = 0;
  for (const std::string& file : FilesBelow(out)) {
    if (LooksIncomplete(file)) {
      ++incomplete;
      continue;
    }
    bool matches = false;
    for (const std::string& dir : dirs) {
      matches = matches || (std::filesystem::exists(dir + "/" + file) &&
                            same(out + "/" + file, dir + "/" + file));
    }
    EXPECT_TRUE(matches) << file << " looks complete and is no uninterrupted run's";
  }
  return incomplete;
}

}  // namespace stowsim::testing
