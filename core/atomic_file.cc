#include "core/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace stowsim {

void WriteAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path final_path(path);
  // Keep the final extension so writers that pick a format by extension still work.
  const fs::path tmp = final_path.parent_path() / (".tmp-" + std::to_string(::getpid()) + "-" +
                                                   final_path.filename().string());
  try {
    write(tmp.string());
    if (!fs::exists(tmp)) throw std::runtime_error("writer produced no file for " + path);
    fs::rename(tmp, final_path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void WriteTextAtomically(const std::string& path, const std::string& contents) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << contents;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  });
}

}  // namespace stowsim
