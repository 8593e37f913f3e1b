#pragma once
/// @file Atomic file output: a file appears under its final name only when complete.

#include <cstddef>
#include <functional>
#include <string>

namespace stowsim {

/// Calls `write(tmp_path)` to produce the file under a temporary name in the same
/// directory, then renames it to `path`. If `write` throws, the temporary file is
/// removed and the exception propagates; `path` is never left half-written.
void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `size` bytes at `data` to `path` atomically (WriteAtomically), the
/// write and the close checked: throws as ThrowCannotWrite when the disk
/// refuses them (a full disk, a quota).
void WriteBytesAtomically(const std::string& path, const char* data, size_t size);

/// Throws std::runtime_error "cannot write <path>: <cause>", the cause being
/// the system's message for errno as the failed call left it ("No space left
/// on device"), or "cannot write <path>" when errno is 0. For the writers that
/// WriteAtomically calls: they name the final path, not the temporary one,
/// which is gone by the time the message is read.
[[noreturn]] void ThrowCannotWrite(const std::string& path);

/// The same guarantee for a file written over time: write to tmp_path(), then
/// Commit() renames it to `path`. Destroyed without Commit() (an exception, a
/// stopped run), it removes the temporary file. The temporary is
/// `.tmp-<pid>@<host>-<name>` beside `path`; a killed process cannot remove
/// its own, so each AtomicFile first removes those of `path` whose process on
/// this host is gone (docs/reliability.md: a rerun leaves no litter).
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
