#include "core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "core/output_lock.h"

namespace stowsim {

namespace fs = std::filesystem;

namespace {

/// Removes the temporaries of `final_path` that writers on this host left when
/// they were killed: .tmp-<pid>@<host>-<name> whose process is gone. Those of a
/// live process, or of another host (which may still be writing), stay.
void RemoveTemporariesOfKilledWriters(const fs::path& final_path, const std::string& host) {
  const std::string suffix = "@" + host + "-" + final_path.filename().string();
  std::error_code error;
  const fs::path dir = final_path.parent_path().empty() ? "." : final_path.parent_path();
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(".tmp-", 0) != 0 || name.size() <= 5 + suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string pid = name.substr(5, name.size() - 5 - suffix.size());
    bool digits = pid.size() <= 9;
    for (const char c : pid) digits = digits && std::isdigit(static_cast<unsigned char>(c));
    if (!digits) continue;
    if (kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const fs::path final_path(path_);
  const std::string host = HostName();
  RemoveTemporariesOfKilledWriters(final_path, host);
  // Keep the final extension so writers that pick a format by extension still work.
  tmp_ = (final_path.parent_path() / (".tmp-" + std::to_string(::getpid()) + "@" + host + "-" +
                                      final_path.filename().string()))
             .string();
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove(tmp_, ignored);
}

void AtomicFile::Commit() {
  if (!fs::exists(tmp_)) throw std::runtime_error("writer produced no file for " + path_);
  fs::rename(tmp_, path_);
  committed_ = true;
}

void WriteAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  AtomicFile file(path);
  write(file.tmp_path());
  file.Commit();
}

void WriteTextAtomically(const std::string& path, const std::string& contents) {
  WriteBytesAtomically(path, contents.data(), contents.size());
}

void WriteBytesAtomically(const std::string& path, const char* data, size_t size) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    errno = 0;
    out.write(data, static_cast<std::streamsize>(size));
    out.close();
    if (!out) ThrowCannotWrite(path);
  });
}

void ThrowCannotWrite(const std::string& path) {
  const int error = errno;
  throw std::runtime_error("cannot write " + path +
                           (error != 0 ? std::string(": ") + std::strerror(error) : ""));
}

}  // namespace stowsim
