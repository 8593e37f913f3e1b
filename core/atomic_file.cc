#include "core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace stowsim {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const fs::path final_path(path_);
  // Keep the final extension so writers that pick a format by extension still work.
  tmp_ = (final_path.parent_path() /
          (".tmp-" + std::to_string(::getpid()) + "-" + final_path.filename().string()))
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
