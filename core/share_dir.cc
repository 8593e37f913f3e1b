#include "core/share_dir.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace stowsim {
namespace {

namespace fs = std::filesystem;

bool HoldsData(const fs::path& dir) {
  std::error_code error;
  return fs::is_regular_file(dir / "assets" / "blade.urdf", error);
}

/// The executable or shared object this function was linked into.
fs::path CodeFile() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&CodeFile), &info) == 0 || info.dli_fname == nullptr) {
    return {};
  }
  std::error_code error;
  const fs::path file = fs::weakly_canonical(fs::path(info.dli_fname), error);
  return error ? fs::path(info.dli_fname) : file;
}

}  // namespace

std::string StowsimRoot() {
  if (const char* env = std::getenv("STOWSIM_ROOT"); env != nullptr && *env != '\0') return env;
  std::vector<fs::path> tried;
  const fs::path code = CodeFile();
  if (!code.empty()) {
    const fs::path dir = code.parent_path();
    tried.push_back(dir.parent_path() / "share" / "stowsim");  // <prefix>/bin/stowsim
    tried.push_back(dir / "share");                            // <package>/stowsim/_core.so
    tried.push_back(dir.parent_path() / "share");              // <package>/stowsim/bin/stowsim
  }
  tried.push_back(STOWSIM_SOURCE_ROOT);
  for (const fs::path& dir : tried) {
    if (HoldsData(dir)) return dir.string();
  }
  std::string places;
  for (const fs::path& dir : tried) places += (places.empty() ? "" : ", ") + dir.string();
  throw std::runtime_error("stowsim's data (assets/blade.urdf) is in none of " + places +
                           "; set STOWSIM_ROOT to the directory holding assets/ and scenes/");
}

std::string BladeUrdfPath() { return StowsimRoot() + "/assets/blade.urdf"; }

}  // namespace stowsim
