// Dataset generation: identical shards from two runs and from 1 vs 2 threads,
// complete shards skipped on a rerun, stale temporaries ignored.
#include "generator/generate.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "io/dataset.h"
#include "tests/testing/data_version.h"

namespace stowsim::generator {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

GenerateOptions Small(const std::string& out, int threads) {
  GenerateOptions o;
  o.config_path = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  o.episodes = 4;
  o.shard_count = 2;
  o.out_dir = out;
  o.threads = threads;
  o.seed = 11;
  o.progress = false;
  return o;
}

TEST(GenerateTest, SameShardsFromTwoRunsAndAnyThreadCount) {
  const fs::path base = fs::path(::testing::TempDir()) / "generate_same";
  fs::remove_all(base);
  RunGenerate(Small((base / "a").string(), 1));
  RunGenerate(Small((base / "b").string(), 1));
  const DatasetSummary c = RunGenerate(Small((base / "c").string(), 2));
  EXPECT_EQ(c.episodes, 4);
  if (fs::exists("/proc/self/status")) {
    // Two shards: the first one's peak, then the last one's from a reset.
    EXPECT_GT(c.peak_rss_first_mb, 0);
    EXPECT_GE(c.peak_rss_mb, c.peak_rss_first_mb);
    if (std::ofstream("/proc/self/clear_refs")) {
      EXPECT_GT(c.peak_rss_last_mb, 0);
      EXPECT_GE(c.peak_rss_mb, c.peak_rss_last_mb);
    }
  }
  for (const char* name : {"shard-00000-of-00002.h5", "shard-00001-of-00002.h5"}) {
    const std::string a = Bytes(base / "a" / name);
    ASSERT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, Bytes(base / "b" / name)) << name << " differs between runs";
    EXPECT_EQ(a, Bytes(base / "c" / name)) << name << " differs between 1 and 2 threads";
  }
}

TEST(GenerateTest, OneMachinesShardPlusTheRestEqualsOneRun) {
  const fs::path base = fs::path(::testing::TempDir()) / "generate_shards";
  fs::remove_all(base);
  RunGenerate(Small((base / "whole").string(), 1));
  GenerateOptions first = Small((base / "split").string(), 1);
  first.only_shard = 1;  // machine 1 of 2
  const DatasetSummary part = RunGenerate(first);
  EXPECT_EQ(part.episodes, 2);
  // A stale temporary from a killed run must be ignored and replaced.
  std::ofstream(base / "split" / ".tmp-999-shard-00000-of-00002.h5") << "half a shard";
  const DatasetSummary rest = RunGenerate(Small((base / "split").string(), 1));
  EXPECT_EQ(rest.generated, 2) << "the complete shard is skipped";
  if (fs::exists("/proc/self/status")) {
    // The memory windows count the generated shards: one, so no last tenth.
    EXPECT_GT(rest.peak_rss_first_mb, 0);
    EXPECT_EQ(rest.peak_rss_last_mb, 0);
  }
  EXPECT_EQ(rest.episodes, 4);
  for (const char* name : {"shard-00000-of-00002.h5", "shard-00001-of-00002.h5"}) {
    EXPECT_EQ(Bytes(base / "whole" / name), Bytes(base / "split" / name)) << name;
  }
  EXPECT_EQ(InspectDataset((base / "split").string()).episodes, 4);
}

/// The InputError message of `run`, or a note that it threw none.
std::string InputErrorOf(const std::function<void()>& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

/// The shards and temporaries in `dir` (none when it does not exist).
std::vector<std::string> ShardsAndTemporaries(const fs::path& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("shard-", 0) == 0 || name.rfind(".tmp-", 0) == 0) found.push_back(name);
  }
  return found;
}

TEST(GenerateTest, BadOptionsAreRefusedBeforeAnyWork) {
  const fs::path out = fs::path(::testing::TempDir()) / "generate_bad";
  fs::remove_all(out);
  const auto refused = [&](const GenerateOptions& o) {
    return InputErrorOf([&] { RunGenerate(o); });
  };
  GenerateOptions o = Small(out.string(), 1);
  o.only_shard = 5;
  EXPECT_EQ(refused(o), "command line: --shard i = 5, must be < N = 2");
  o = Small(out.string(), 1);
  o.episodes = 0;
  EXPECT_EQ(refused(o), "command line: --episodes = 0, must be >= 1");
  o = Small(out.string(), 1);
  o.shard_count = 5;  // more shards than the 4 episodes
  EXPECT_EQ(refused(o), "command line: --shard N = 5, must be <= --episodes");
  o = Small(out.string(), 0);
  EXPECT_EQ(refused(o), "command line: --threads = 0, must be >= 1");
  o = Small(out.string(), 1);
  o.shard_count = 0;
  o.episodes_per_shard = 0;
  EXPECT_EQ(refused(o), "command line: --episodes-per-shard = 0, must be >= 1");
  EXPECT_EQ(ShardsAndTemporaries(out), std::vector<std::string>{})
      << "a refused run must not write a shard or a temporary";

  const std::string missing = ::testing::TempDir() + "/no_such_dataset";
  EXPECT_EQ(InputErrorOf([&] { InspectDataset(missing); }),
            missing + ": directory = (missing), must be a dataset directory");
}

TEST(GenerateTest, AShardOfAnotherRunIsNotResumedOver) {
  // A rerun skips complete shards; one made by another run (another seed,
  // dataset size, family text or data version) is refused, naming the shard,
  // and the run writes nothing beside it.
  const fs::path out = fs::path(::testing::TempDir()) / "generate_other_run";
  fs::remove_all(out);
  GenerateOptions first = Small(out.string(), 1);
  first.only_shard = 0;
  RunGenerate(first);
  const std::string shard = (out / "shard-00000-of-00002.h5").string();
  const auto refused = [&](const GenerateOptions& o) {
    return InputErrorOf([&] { RunGenerate(o); });
  };
  const std::string advice = " (a shard of another run: use another --out or remove it)";
  GenerateOptions o = Small(out.string(), 1);
  o.seed = 12;
  EXPECT_EQ(refused(o), shard + ": base_seed = 11, differs from this run's --seed 12" + advice);
  o = Small(out.string(), 1);
  o.episodes = 6;  // still 2 shards
  EXPECT_EQ(refused(o),
            shard + ": episodes_total = 4, differs from this run's --episodes 6" + advice);
  o = Small(out.string(), 1);
  o.config_path = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";
  EXPECT_EQ(refused(o), shard +
                            ": config_yaml = (family sparse), differs from the text of this "
                            "run's --config " +
                            o.config_path + advice);
  testing::SetDataVersion(shard, std::nullopt);  // as written before data versions
  EXPECT_EQ(refused(Small(out.string(), 1)),
            shard + ": data_version = 1, differs from this stowsim's " +
                std::to_string(io::kDataVersion) + advice);
  EXPECT_EQ(ShardsAndTemporaries(out), std::vector<std::string>{"shard-00000-of-00002.h5"})
      << "a refused resume must write nothing";
  testing::SetDataVersion(shard, io::kDataVersion);
  EXPECT_EQ(RunGenerate(Small(out.string(), 1)).generated, 2) << "the same run resumes";
}

}  // namespace
}  // namespace stowsim::generator
