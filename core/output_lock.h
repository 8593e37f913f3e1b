#pragma once
/// @file One writer per output: a command that writes into a folder (`generate
/// --out`, `train --out`, …) holds that folder's lock file while it runs, so
/// that a second run started on the same folder refuses at once instead of
/// interleaving its files with the first's.
///
/// The lock is the file <dir>/.stowsim.lock, held with flock(2) for the life of
/// the OutputLock and holding one line "<host> <pid> <command>" of its holder.
/// A live holder keeps the flock, so on one host a lock file whose flock is
/// free is stale (its holder was killed) and is taken over. A lock file written
/// on another host is reported and never broken: flock does not reach across
/// every network file system, so that holder may still be running.
///
/// Tested in tests/core/output_lock_test.cc.

#include <stdexcept>
#include <string>

namespace stowsim {

/// The lock file's name inside the folder.
inline constexpr char kOutputLockName[] = ".stowsim.lock";

class OutputLock {
 public:
  /// Takes the lock of `dir` (created if missing) for `command` ("generate").
  /// Throws OutputLockHeld when a live process on this host holds it, or when
  /// the lock file was written on another host. `name` is the lock file's name
  /// in `dir`: runs that write disjoint parts of one folder (`generate --shard
  /// i/N` on N machines) each lock their own part.
  OutputLock(const std::string& dir, const std::string& command,
             const std::string& name = kOutputLockName);
  /// Releases the lock and removes the lock file.
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

/// The refusal: "<dir>/.stowsim.lock: held by pid <pid> on <host> (`stowsim
/// <command>`): another run writes into <dir>; wait for it, or use another
/// folder" (for another host, the rule says to remove the file once that run
/// is over). A runtime failure, not bad input: the CLI exits with code 1.
class OutputLockHeld : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// This machine's host name (gethostname), as lock files record it.
std::string HostName();

}  // namespace stowsim
