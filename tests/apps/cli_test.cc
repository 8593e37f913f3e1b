// The stowsim program as a user runs it: byte-identical outputs for the same
// seed across runs and thread counts, one-line errors with exit code 2 on bad
// input, and --help that lists the options; train and distill refuse datasets
// of different data versions unless --allow-mixed-versions.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/output_lock.h"
#include "io/dataset.h"
#include "tests/testing/data_version.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

using ::testing::HasSubstr;

using Result = testing::StowsimResult;
using testing::ReadBytes;
using testing::RunStowsim;

const std::string kDefault = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";

TEST(CliTest, SameSeedGivesByteIdenticalFilesAcrossRunsAndThreadCounts) {
  const std::string base = ::testing::TempDir() + "/cli_det";
  std::filesystem::remove_all(base);
  const std::string runs[] = {"a --threads 1", "b --threads 1", "c --threads 2"};
  for (const std::string& run : runs) {
    const std::string dir = base + "/" + run.substr(0, 1);
    const Result r =
        RunStowsim("scene --config " + kDefault + " --seed 5 --out " + dir + run.substr(1));
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  for (const char* file : {"rgb.png", "depth.png", "mask.png", "scene.json", "scene.ply"}) {
    const std::string a = ReadBytes(base + "/a/" + file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, ReadBytes(base + "/b/" + file)) << file << " differs between two runs";
    EXPECT_EQ(a, ReadBytes(base + "/c/" + file)) << file << " differs between 1 and 2 threads";
  }
}

TEST(CliTest, DefaultSceneFamilyIsFoundFromAnyDirectory) {
  const std::string base = ::testing::TempDir() + "/cli_cwd";
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base + "/elsewhere");
  ASSERT_EQ(
      RunStowsim("scene --config " + kDefault + " --seed 5 --out " + base + "/given").exit_code, 0);
  // Without --config, from a directory that holds no scenes/.
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base + "/elsewhere");
  const Result r = RunStowsim("scene --seed 5 --out " + base + "/default");
  std::filesystem::current_path(cwd);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(ReadBytes(base + "/default/scene.json"), ReadBytes(base + "/given/scene.json"));
  EXPECT_THAT(RunStowsim("generate --help").out, HasSubstr(kDefault))
      << "--help must show the file the default reads";
}

TEST(CliTest, BadConfigIsOneLineWithFileFieldValueAndExitCode2) {
  std::ifstream in(kDefault);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("count: [7, 15]"), 14, "count: [-3, 15]");
  const std::string path = ::testing::TempDir() + "/bad_family.yaml";
  std::ofstream(path) << yaml;
  const std::string out = ::testing::TempDir() + "/cli_bad";
  const Result r = RunStowsim("scene --config " + path + " --seed 1 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + path + ": items.count = -3, must be >= 1\n");
  EXPECT_FALSE(std::filesystem::exists(out + "/scene.json"))
      << "nothing may be written on bad input";
}

TEST(CliTest, UnknownMethodIsOneLineExit2BeforeAnyWork) {
  const std::string out = ::testing::TempDir() + "/cli_bad_method";
  const std::string choices =
      "vulcanvoxel|rgb-fm|pc-fm|voxel-fm-pose|voxel-fm-voxel|voxel-fm-voxel-bce|vv-distill";
  const Result demo = RunStowsim("demo --methods vulcanvoxel,diffusion --out " + out);
  EXPECT_EQ(demo.exit_code, 2);
  EXPECT_EQ(demo.err,
            "error: command line: --methods = vulcanvoxel,diffusion, must be all or a "
            "comma-separated list of " +
                choices + "\n");
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing may be written on bad input";
  const Result train = RunStowsim("train --method diffusion --data " + out + " --out " + out);
  EXPECT_EQ(train.exit_code, 2);
  EXPECT_EQ(train.err,
            "error: command line: --method = diffusion, must be one of " + choices + "\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliTest, CostRefusesAnUnknownStrategyOrMeshesInOneLine) {
  // Refused before the scene is read (there is none).
  const std::string cost =
      "cost --scene nothing.json --pose \"-0.02 0 0.1 1 0 0 0\" --extension 0.2 ";
  const Result strategy = RunStowsim(cost + "--strategy sideways");
  EXPECT_EQ(strategy.exit_code, 2);
  EXPECT_EQ(strategy.err,
            "error: command line: --strategy = sideways, must be one of direct, corner, wall\n");
  EXPECT_EQ(RunStowsim(cost + "--strategy Wall --against both").err,
            "error: command line: --against = both, must be one of reconstructed, true\n");
}

TEST(CliTest, UsageErrorsExitWith2) {
  EXPECT_EQ(RunStowsim("scene --seed 1").exit_code, 2);  // --out is required
  EXPECT_EQ(RunStowsim("frobnicate").exit_code, 2);
  EXPECT_EQ(RunStowsim("scene --out /tmp/x --threads 0").exit_code, 2);
}

TEST(CliTest, HelpListsEveryOption) {
  const Result r = RunStowsim("scene --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--config", "--seed", "--out", "--threads", "--noise-free"}) {
    EXPECT_THAT(r.out, HasSubstr(option));
  }
  EXPECT_THAT(RunStowsim("--help").out, HasSubstr("scene"));
}

TEST(CliTest, VoxelizeAddsPerceptionToAnExistingDataset) {
  const std::string base = ::testing::TempDir() + "/cli_voxelize";
  std::filesystem::remove_all(base);
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  ASSERT_EQ(RunStowsim("generate --config " + sparse + " --episodes 2 --out " + base +
                       "/data --quiet --no-perception")
                .exit_code,
            0);
  // Without perception, the reconstructed protocol is refused with a hint.
  const std::string pose = " --pose \"-0.02 0 0.1 1 0 0 0\" --extension 0.2";
  const Result before =
      RunStowsim("cost --data " + base + "/data --episode 1 --against reconstructed" + pose);
  EXPECT_EQ(before.exit_code, 2);
  EXPECT_THAT(before.err, HasSubstr("stowsim voxelize"));
  const Result first = RunStowsim("voxelize --data " + base + "/data");
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_THAT(first.out, HasSubstr("voxelized 1 shard(s), 0 already done"));
  EXPECT_THAT(RunStowsim("voxelize --data " + base + "/data").out,
              HasSubstr("voxelized 0 shard(s), 1 already done"));
  const Result cost =
      RunStowsim("cost --data " + base + "/data --episode 1 --against reconstructed" + pose);
  EXPECT_EQ(cost.exit_code, 0) << cost.out;
  EXPECT_THAT(cost.out, HasSubstr("total"));
  ASSERT_EQ(RunStowsim("export-episode --data " + base + "/data --episode 1 --out " + base + "/ep1")
                .exit_code,
            0);
  for (const char* file :
       {"reconstruction.ply", "voxels.png", "blade.ply", "rgb.png", "trajectory.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(base + "/ep1/" + file)) << file;
  }
}

TEST(CliTest, TrainReadsEveryDatasetGiven) {
  const std::string base = ::testing::TempDir() + "/cli_train_two";
  std::filesystem::remove_all(base);
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  for (const std::string seed : {"1", "2"}) {
    ASSERT_EQ(RunStowsim("generate --config " + sparse + " --episodes 2 --seed " + seed +
                         " --out " + base + "/d" + seed + " --quiet --no-replay")
                  .exit_code,
              0);
  }
  const std::string train =
      "train --epochs 1 --batch 2 --threads 1 --val-fraction 0 --quiet --out ";
  const Result two =
      RunStowsim(train + base + "/run2 --data " + base + "/d1 --data " + base + "/d2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_THAT(
      two.out,
      HasSubstr(
          "train VulcanVoxel: 4 episodes from 2 dataset(s): 4 for training, 0 for validation"));
  const Result one = RunStowsim(train + base + "/run1 --data " + base + "/d1");
  EXPECT_THAT(one.out, HasSubstr("train VulcanVoxel: 2 episodes from 1 dataset(s)"));
  const Result missing =
      RunStowsim(train + base + "/run3 --data " + base + "/d1 --data " + base + "/nothing");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr(base + "/nothing"));
}

TEST(CliTest, TrainAndDistillRefuseMixedDataVersionsUnlessAllowed) {
  const std::string base = ::testing::TempDir() + "/cli_train_versions";
  std::filesystem::remove_all(base);
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  ASSERT_EQ(RunStowsim("generate --config " + sparse + " --episodes 2 --seed 1 --out " + base +
                       "/new --quiet --no-replay")
                .exit_code,
            0);
  // The same data as a shard written before data_version existed (version 1).
  testing::CopyDatasetAsVersion(base + "/new", base + "/old", std::nullopt);
  const std::string version = std::to_string(io::kDataVersion);
  const std::string want = "error: " + base + "/old: data_version = 1, differs from " + base +
                           "/new's data_version = " + version +
                           " (pass --allow-mixed-versions to mix them)\n";
  const std::string train = "train --epochs 1 --batch 2 --threads 1 --val-fraction 0 --quiet";
  const std::string data = " --data " + base + "/new --data " + base + "/old";
  const Result refused = RunStowsim(train + " --out " + base + "/refused" + data);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, want);
  EXPECT_FALSE(std::filesystem::exists(base + "/refused")) << "nothing written on refusal";

  const Result mixed =
      RunStowsim(train + " --out " + base + "/mixed" + data + " --allow-mixed-versions");
  ASSERT_EQ(mixed.exit_code, 0) << mixed.err;
  EXPECT_THAT(mixed.out,
              HasSubstr("note: data versions 1 and " + version +
                        " mixed (--allow-mixed-versions): " + base + "/new data_version " +
                        version + "; " + base + "/old data_version 1\n"));
  EXPECT_THAT(mixed.out, HasSubstr("train VulcanVoxel: 4 episodes from 2 dataset(s)"));

  // distill, taught by the run just trained, refuses the same way.
  const std::string distill = "distill --teacher " + base +
                              "/mixed --epochs 1 --batch 2 --threads 1 --val-fraction 0 --quiet";
  const Result student = RunStowsim(distill + " --out " + base + "/student" + data);
  EXPECT_EQ(student.exit_code, 2);
  EXPECT_EQ(student.err, want);
  EXPECT_FALSE(std::filesystem::exists(base + "/student")) << "nothing written on refusal";
}

TEST(CliTest, KilledGenerateResumesToTheSameDataset) {
  const std::string base = ::testing::TempDir() + "/cli_resume";
  std::filesystem::remove_all(base);
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  const std::string args =
      " --config " + sparse + " --episodes 6 --episodes-per-shard 2 --seed 3 --quiet";
  ASSERT_EQ(RunStowsim("generate --out " + base + "/clean" + args).exit_code, 0);

  // Start a run and kill it (SIGKILL: no cleanup) once its first shard is complete.
  const std::string binary = std::string(STOWSIM_BINARY_DIR) + "/apps/stowsim";
  const std::string killed = base + "/killed";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(binary.c_str(), binary.c_str(), "generate", "--out", killed.c_str(), "--config",
          sparse.c_str(), "--episodes", "6", "--episodes-per-shard", "2", "--seed", "3", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto first = std::filesystem::path(killed) / "shard-00000-of-00003.h5";
  for (int i = 0; i < 6000 && !std::filesystem::exists(first); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(std::filesystem::exists(first)) << "the first shard never appeared";
  const bool finished =
      std::filesystem::exists(std::filesystem::path(killed) / "shard-00002-of-00003.h5");
  if (finished) GTEST_SKIP() << "the run finished before it could be killed";

  ASSERT_EQ(RunStowsim("generate --out " + killed + args).exit_code, 0);
  for (const char* name :
       {"shard-00000-of-00003.h5", "shard-00001-of-00003.h5", "shard-00002-of-00003.h5"}) {
    EXPECT_EQ(ReadBytes(base + "/clean/" + name), ReadBytes(killed + "/" + name)) << name;
  }
  for (const auto& entry : std::filesystem::directory_iterator(killed)) {
    EXPECT_EQ(entry.path().filename().string().rfind(".tmp-", 0), std::string::npos)
        << "a finished run leaves no temporary: " << entry.path();
    EXPECT_NE(entry.path().filename().string(), kOutputLockName)
        << "the killed run's lock was taken over and released";
  }
}

TEST(CliTest, ASecondGenerateOnOneOutRefusesNamingTheLockAndTheFirstFinishes) {
  const std::string base = ::testing::TempDir() + "/cli_two_generates";
  std::filesystem::remove_all(base);
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  const std::string out = base + "/data";
  const std::string args = " --config " + sparse + " --episodes 4 --episodes-per-shard 2 --quiet";
  const std::string binary = std::string(STOWSIM_BINARY_DIR) + "/apps/stowsim";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(binary.c_str(), binary.c_str(), "generate", "--out", out.c_str(), "--config",
          sparse.c_str(), "--episodes", "4", "--episodes-per-shard", "2", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto lock = std::filesystem::path(out) / kOutputLockName;
  for (int i = 0; i < 6000 && ReadBytes(lock.string()).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const Result second = RunStowsim("generate --out " + out + args);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the first run failed";
  if (second.exit_code == 0) GTEST_SKIP() << "the first run finished before the second started";
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_EQ(second.err, "error: " + lock.string() + ": held by pid " + std::to_string(pid) +
                            " on " + HostName() +
                            " (`stowsim generate`): another run writes into " + out +
                            "; wait for it to finish, or use another folder\n");
  // The first run's shards are those of a run alone.
  ASSERT_EQ(RunStowsim("generate --out " + base + "/alone" + args).exit_code, 0);
  for (const char* name : {"shard-00000-of-00002.h5", "shard-00001-of-00002.h5"}) {
    EXPECT_EQ(ReadBytes(out + "/" + name), ReadBytes(base + "/alone/" + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(lock)) << "released when the first run ended";
}

}  // namespace
}  // namespace stowsim
