// `stowsim export-coco` as a user runs it: a small dataset exported with and
// without the progress bar, and one-line refusals with exit code 2 for a
// missing directory and a directory without shards.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/cached_dataset.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ReadBytes;
using testing::RunStowsim;

std::string Base() { return ::testing::TempDir() + "/coco_cli_" + std::to_string(::getpid()); }

/// Exactly one line, ending in a newline.
bool IsOneLine(const std::string& s) {
  return !s.empty() && s.back() == '\n' && s.find('\n') == s.size() - 1;
}

TEST(CocoCliTest, ExportsADatasetWithAProgressBarUnlessQuiet) {
  generator::GenerateOptions o = testing::FamilyOptions("sparse", 2, 3);
  o.replay = false;
  o.perceive = false;
  const std::string data = testing::CachedDataset("coco_cli_sparse", o);
  const std::string out = Base() + "/out";
  fs::remove_all(out);
  const testing::StowsimResult loud = RunStowsim("export-coco --data " + data + " --out " + out);
  ASSERT_EQ(loud.exit_code, 0) << loud.out;
  EXPECT_THAT(loud.out, HasSubstr(out + "/instances.json: 2 images, "));
  EXPECT_THAT(loud.err, HasSubstr("export-coco")) << "the progress bar";
  const std::string json = ReadBytes(out + "/instances.json");
  EXPECT_THAT(
      json, HasSubstr("\"command\":\"stowsim export-coco --data " + data + " --out " + out + "\""));
  EXPECT_TRUE(fs::exists(out + "/images/shard-00000-of-00001-00000001.png"));

  const testing::StowsimResult quiet =
      RunStowsim("export-coco --quiet --data " + data + " --out " + out);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.out;
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(ReadBytes(out + "/instances.json"), json) << "a rerun writes the same bytes";
}

TEST(CocoCliTest, MissingDirectoryIsOneLineAndExitCode2) {
  const std::string missing = Base() + "/no_such_dir";
  fs::remove_all(missing);
  const testing::StowsimResult r =
      RunStowsim("export-coco --data " + missing + " --out " + Base() + "/out_missing");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(IsOneLine(r.err)) << r.err;
  EXPECT_EQ(r.err, "error: " + missing + ": directory = (missing), must be a dataset directory\n");
}

TEST(CocoCliTest, DirectoryWithoutShardsIsOneLineAndExitCode2) {
  const std::string dir = Base() + "/not_a_dataset";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/shard-1-of-2.h5") << "not a shard name stowsim writes\n";
  const testing::StowsimResult r =
      RunStowsim("export-coco --data " + dir + " --out " + Base() + "/out_empty");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(IsOneLine(r.err)) << r.err;
  EXPECT_EQ(r.err, "error: " + dir +
                       ": shards = (none), must hold at least one complete shard-*-of-*.h5\n");
  EXPECT_FALSE(fs::exists(Base() + "/out_empty/instances.json"));
}

}  // namespace
}  // namespace stowsim
