// Writers on a full disk: each fails with one line naming the final path and
// the system's cause, exits the way the CLI does (code 1, no signal: HDF5's
// shutdown crashed here once, SIGSEGV in H5F__close_cb), and leaves no file
// behind: no temporary file, no lock, nothing that looks complete. The disk is
// a 192 KB tmpfs mounted for the test (root: CI runs as root; elsewhere the
// tests are skipped, saying why). Each write runs in a child process, which
// exits with exit(), so every library's exit handlers run as in the CLI.
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/voxel_grid.h"
#include "generator/generate.h"
#include "io/predictions.h"
#include "io/scene_io.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/testing/cached_dataset.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string Root(const std::string& relative) {
  return std::string(STOWSIM_SOURCE_ROOT) + "/" + relative;
}

/// How a child process that ran one write ended.
struct Outcome {
  bool exited = false;  ///< by exit(), not by a signal
  int code = -1;        ///< its exit code (1: the write threw)
  int signal = 0;
  std::string message;  ///< what the write threw ("" when it did not)
};

class DiskFullTest : public ::testing::Test {
 protected:
  void SetUp() override {
    disk_ =
        (fs::temp_directory_path() / ("stowsim_disk_full_" + std::to_string(getpid()))).string();
    fs::create_directories(disk_);
    if (mount("tmpfs", disk_.c_str(), "tmpfs", 0, "size=192k") != 0) {
      GTEST_SKIP() << "cannot mount a 192 KB tmpfs at " << disk_ << " (" << std::strerror(errno)
                   << "): these tests need root";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) umount2(disk_.c_str(), MNT_DETACH);
    std::error_code ignored;
    fs::remove_all(disk_, ignored);
  }

  /// Runs `write` in a child process that exits 0 after it, or prints what it
  /// threw to the parent and exits 1, as the CLI does.
  static Outcome InChild(const std::function<void()>& write) {
    int pipe_fds[2];
    if (pipe(pipe_fds) != 0) return {};
    const pid_t child = fork();
    if (child == 0) {
      close(pipe_fds[0]);
      int code = 0;
      std::string message;
      try {
        write();
      } catch (const std::exception& e) {
        message = e.what();
        code = 1;
      }
      (void)!::write(pipe_fds[1], message.data(), message.size());
      close(pipe_fds[1]);
      std::exit(code);
    }
    close(pipe_fds[1]);
    Outcome outcome;
    char buf[4096];
    for (ssize_t n; (n = read(pipe_fds[0], buf, sizeof buf)) > 0;) outcome.message.append(buf, n);
    close(pipe_fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    outcome.exited = WIFEXITED(status);
    outcome.code = outcome.exited ? WEXITSTATUS(status) : -1;
    outcome.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    return outcome;
  }

  /// Every file left below the disk, as paths relative to it, joined by ", "
  /// ("" when none is left).
  std::string FilesLeft() const {
    std::string joined;
    for (const std::string& file : FileList()) joined += (joined.empty() ? "" : ", ") + file;
    return joined;
  }
  std::vector<std::string> FileList() const {
    std::vector<std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(disk_)) {
      if (!entry.is_directory()) files.push_back(fs::relative(entry.path(), disk_).string());
    }
    return files;
  }

  /// The outcome a full disk must give: exit code 1 and no signal, one line
  /// naming `path` and the cause.
  static void ExpectRefusal(const Outcome& outcome, const std::string& path) {
    EXPECT_TRUE(outcome.exited) << "killed by signal " << outcome.signal;
    EXPECT_EQ(outcome.code, 1);
    EXPECT_THAT(outcome.message, StartsWith("cannot write " + path + ": "));
    EXPECT_THAT(outcome.message, HasSubstr("No space left on device"));
    EXPECT_EQ(outcome.message.find('\n'), std::string::npos) << outcome.message;
  }

  std::string disk_;
  bool mounted_ = false;
};

TEST_F(DiskFullTest, GenerateFailsNamingItsShardAndLeavesNothing) {
  const generator::GenerateOptions o = testing::BareFamilyOptions("default", 3, 7, disk_ + "/data");
  const Outcome outcome = InChild([&] { generator::RunGenerate(o); });
  ExpectRefusal(outcome, o.out_dir + "/shard-00000-of-00001.h5");
  EXPECT_EQ(FilesLeft(), "");  // no shard, no temporary, no lock
}

TEST_F(DiskFullTest, APredictionFileFailsNamingItselfAndLeavesNothing) {
  io::PredictionFile file;
  file.method = "full disk";
  file.k = 1;
  file.candidates = 1;
  Rng rng(11);
  for (uint64_t i = 0; i < 64; ++i) {  // 64 x 32 KB of random 0/1: about 256 KB compressed
    io::EpisodePrediction p;
    p.episode = i;
    p.top_k = {{StraightPlacement(0.0, 0.0, 0.05, 0.0, 0.1), 1.0}};
    p.blade_occupancy.assign(kVoxelCount, 0);
    for (uint8_t& v : p.blade_occupancy) v = static_cast<uint8_t>(rng.UniformInt(0, 1));
    file.episodes.push_back(p);
  }
  const std::string path = disk_ + "/pred.h5";
  ExpectRefusal(InChild([&] { io::WritePredictions(path, file); }), path);
  EXPECT_EQ(FilesLeft(), "");
}

TEST_F(DiskFullTest, ASceneFolderFailsNamingTheImageAndLeavesNoSceneJson) {
  const std::string dir = disk_ + "/scene";
  // All in the child, so that this process never starts Mesa's threads (a
  // later fork would inherit its exit handlers without them).
  const Outcome outcome = InChild([&] {
    const sim::SceneConfig config = sim::LoadSceneConfig(Root("scenes/default.yaml"));
    const sim::Scene scene = sim::GenerateScene(config, 3);
    sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
    const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, false);
    io::WriteSceneDirectory(scene, view, dir);
  });
  EXPECT_TRUE(outcome.exited) << "killed by signal " << outcome.signal;
  EXPECT_EQ(outcome.code, 1);
  EXPECT_THAT(outcome.message, StartsWith("cannot write " + dir + "/"));
  EXPECT_THAT(outcome.message, HasSubstr("No space left on device"));
  // scene.json is written last: without it the folder does not look complete.
  for (const std::string& file : FileList()) {
    EXPECT_THAT(file, Not(HasSubstr("scene.json")));
    EXPECT_THAT(file, Not(HasSubstr(".tmp")));
  }
}

TEST_F(DiskFullTest, ATextFileFailsNamingItselfAndLeavesNothing) {
  const std::string path = disk_ + "/report.csv";
  ExpectRefusal(InChild([&] { WriteTextAtomically(path, std::string(300 * 1024, 'x')); }), path);
  EXPECT_EQ(FilesLeft(), "");
}

}  // namespace
}  // namespace stowsim
