// Kill points inside the process, for the library writers (the release and the
// sanitizer jobs; the sweep of the stowsim program itself is
// kill_sweep_cli.cc, release only): the fault shim (fault_shim.cc) is linked
// into this test, and a forked child sets it and runs one writer, as the CLI
// would, exiting with exit(). An uninterrupted child counts the calls that
// change files and gives the reference; a child killed (SIGKILL) at a
// seed-drawn call must leave only files of the reference or files that look
// incomplete, and a child rerunning the writer must end with exactly the
// reference's files.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/blade.h"
#include "generator/generate.h"
#include "io/predictions.h"
#include "tests/faults/fault_files.h"
#include "tests/faults/fault_shim.h"
#include "tests/testing/cached_dataset.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using testing::FilesBelow;
using testing::ReadBytes;

/// Runs `write` in a forked child with the shim set to `spec`; returns whether
/// the child was killed by SIGKILL, and its exit code otherwise.
std::pair<bool, int> InChild(const std::string& spec, const std::function<void()>& write) {
  const pid_t child = fork();
  if (child == 0) {
    stowsim_fault_shim_set(spec.c_str());
    int code = 0;
    try {
      write();
    } catch (const std::exception&) {
      code = 1;
    }
    std::exit(code);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return {WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL,
          WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

class KillPointsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/kill_points_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// Sweeps `write(out)` (`out` a folder it writes into): `points` seed-drawn
  /// kill points, or every call when there are fewer.
  void Sweep(const std::string& name, int points,
             const std::function<void(const std::string& out)>& write) {
    const std::string reference = dir_ + "/reference", out = dir_ + "/out";
    const auto [killed, code] = InChild("count:" + dir_ + "/count.txt", [&] { write(reference); });
    ASSERT_FALSE(killed);
    ASSERT_EQ(code, 0);
    const long long calls = std::atoll(ReadBytes(dir_ + "/count.txt").c_str());
    ASSERT_GT(calls, 0) << "the shim saw no write";
    const std::vector<std::string> files = FilesBelow(reference);
    for (const long long n : testing::KillPoints(name, points, calls)) {
      SCOPED_TRACE(name + " killed at call " + std::to_string(n) + " of " + std::to_string(calls));
      fs::remove_all(out);
      ASSERT_TRUE(InChild("kill:" + std::to_string(n), [&] { write(out); }).first);
      testing::ExpectOnlyFilesOf(out, {reference}, [](const std::string& a, const std::string& b) {
        return ReadBytes(a) == ReadBytes(b);
      });
      const auto [rerun_killed, rerun_code] = InChild("", [&] { write(out); });
      ASSERT_FALSE(rerun_killed);
      ASSERT_EQ(rerun_code, 0);
      ASSERT_EQ(FilesBelow(out), files) << "the rerun's files";
      for (const std::string& file : files) {
        EXPECT_EQ(ReadBytes(out + "/" + file), ReadBytes(reference + "/" + file)) << file;
      }
    }
  }

  std::string dir_;
};

TEST_F(KillPointsTest, AKilledGenerateLeavesWholeShardsOnlyAndResumesToTheSameDataset) {
  // Two episodes in two shards, killed at two calls: under ASan each run
  // takes seconds.
  Sweep("generate", 2, [](const std::string& out) {
    generator::GenerateOptions o = testing::BareFamilyOptions("sparse", 2, 3, out);
    o.shard_count = 2;
    generator::RunGenerate(o);
  });
}

TEST_F(KillPointsTest, APredictionFileKilledAtAnyCallIsAbsentOrWhole) {
  io::PredictionFile file;
  file.method = "kill points";
  file.k = 2;
  file.candidates = 3;
  for (uint64_t i = 0; i < 3; ++i) {
    io::EpisodePrediction p;
    p.episode = i;
    p.top_k = {{StraightPlacement(0.0, 0.01 * i, 0.05, 0.0, 0.1), 1.0}};
    p.candidates = {{StraightPlacement(0.0, -0.01 * i, 0.06, 0.0, 0.12), 0.5}};
    file.episodes.push_back(p);
  }
  Sweep("predictions", 1000, [&](const std::string& out) {
    fs::create_directories(out);
    io::WritePredictions(out + "/pred.h5", file);
  });
}

}  // namespace
}  // namespace stowsim
