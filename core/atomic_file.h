#pragma once
/// @file Atomic file output: a file appears under its final name only when complete.

#include <functional>
#include <string>

namespace stowsim {

/// Calls `write(tmp_path)` to produce the file under a temporary name in the same
/// directory, then renames it to `path`. If `write` throws, the temporary file is
/// removed and the exception propagates; `path` is never left half-written.
void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// The same guarantee for a file written over time: write to tmp_path(), then
/// Commit() renames it to `path`. Destroyed without Commit() (an exception, a
/// stopped run), it removes the temporary file.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& tmp_path() const { return tmp_; }
  /// Renames the temporary file to the final path; throws if it does not exist.
  void Commit();

 private:
  std::string path_, tmp_;
  bool committed_ = false;
};

/// Writes `contents` to `path` atomically.
void WriteTextAtomically(const std::string& path, const std::string& contents);

}  // namespace stowsim
