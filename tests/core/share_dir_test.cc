// StowsimRoot (core/share_dir.h): $STOWSIM_ROOT wins; a build finds the source
// tree; a copy of this very executable placed as <prefix>/bin/<name> with
// <prefix>/share/stowsim/assets/blade.urdf finds that share directory, and one
// placed as <package>/stowsim/<name> or <package>/stowsim/bin/<name> finds
// <package>/stowsim/share: the installed CLI's, the installed Python
// extension's and the wheel's CLI's layouts.
#include "core/share_dir.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace stowsim {
namespace {

namespace fs = std::filesystem;

/// Restores an environment variable when the test ends.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    had_ = std::getenv(name) != nullptr;
    if (value) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

/// Run as a copy of this executable by the layout tests below (with
/// STOWSIM_SHARE_DIR_PRINT set), the program prints StowsimRoot() between
/// markers before any test runs, and exits.
const bool kPrintedRoot = [] {
  if (std::getenv("STOWSIM_SHARE_DIR_PRINT") == nullptr) return false;
  std::printf("ROOT[%s]\n", StowsimRoot().c_str());
  std::fflush(stdout);
  std::_Exit(0);
}();

/// Runs a copy of this executable at `exe` with STOWSIM_ROOT unset and
/// returns the root it prints.
std::string RootSeenFrom(const fs::path& exe) {
  fs::create_directories(exe.parent_path());
  fs::copy_file("/proc/self/exe", exe, fs::copy_options::overwrite_existing);
  const std::string command =
      "env -u STOWSIM_ROOT STOWSIM_SHARE_DIR_PRINT=1 '" + exe.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  if (pipe) pclose(pipe);
  const size_t at = out.find("ROOT[");
  if (at == std::string::npos) return "(none in: " + out + ")";
  return out.substr(at + 5, out.find("]\n", at) - at - 5);
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_share_dir_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void PlaceData(const fs::path& share) {
  fs::create_directories(share / "assets");
  std::ofstream(share / "assets" / "blade.urdf") << "<robot name=\"blade\"/>\n";
}

TEST(ShareDirTest, TheEnvironmentWins) {
  const ScopedEnv env("STOWSIM_ROOT", "/some/where");
  EXPECT_EQ(StowsimRoot(), "/some/where");
  EXPECT_EQ(BladeUrdfPath(), "/some/where/assets/blade.urdf");
}

TEST(ShareDirTest, ABuildFindsItsSourceTree) {
  const ScopedEnv env("STOWSIM_ROOT", nullptr);
  EXPECT_EQ(fs::weakly_canonical(StowsimRoot()), fs::weakly_canonical(STOWSIM_SOURCE_ROOT));
  EXPECT_TRUE(fs::exists(BladeUrdfPath()));
}

TEST(ShareDirTest, AnInstalledCliFindsPrefixShareStowsim) {
  const fs::path prefix = FreshDir("prefix");
  PlaceData(prefix / "share" / "stowsim");
  EXPECT_EQ(RootSeenFrom(prefix / "bin" / "stowsim_like"), (prefix / "share" / "stowsim").string());
}

TEST(ShareDirTest, AnInstalledPythonPackageFindsItsShare) {
  const fs::path package = FreshDir("site-packages") / "stowsim";
  PlaceData(package / "share");
  EXPECT_EQ(RootSeenFrom(package / "_core_like"), (package / "share").string());
}

TEST(ShareDirTest, TheWheelsCliFindsItsPackagesShare) {
  const fs::path package = FreshDir("wheel") / "stowsim";
  PlaceData(package / "share");
  EXPECT_EQ(RootSeenFrom(package / "bin" / "stowsim_like"), (package / "share").string());
}

TEST(ShareDirTest, WithoutDataBesideItTheSourceTreeIsUsed) {
  const fs::path prefix = FreshDir("empty");
  EXPECT_EQ(fs::weakly_canonical(RootSeenFrom(prefix / "bin" / "stowsim_like")),
            fs::weakly_canonical(STOWSIM_SOURCE_ROOT));
}

}  // namespace
}  // namespace stowsim
