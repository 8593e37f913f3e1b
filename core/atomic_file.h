#pragma once
/// @file Atomic file output: a file appears under its final name only when complete.

#include <functional>
#include <string>

namespace stowsim {

/// Calls `write(tmp_path)` to produce the file under a temporary name in the same
/// directory, then renames it to `path`. If `write` throws, the temporary file is
/// removed and the exception propagates; `path` is never left half-written.
void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `contents` to `path` atomically.
void WriteTextAtomically(const std::string& path, const std::string& contents);

}  // namespace stowsim
