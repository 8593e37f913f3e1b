// The dataset index (io/dataset.h OpenDatasets), the one way every
// command, the evaluation, the trainer and the Python package read dataset
// directories: each failure is refused with its one line (a missing
// directory, a file instead of one, a directory with only temporaries and
// other files), every directory is checked before any shard is read, several
// directories keep their order, and shards are ordered by their index, not
// by name order on disk or creation time.
//
// The shards hold bare episodes (an index, a seed, a content hash): the index
// reads only the summaries, which need no scene or images.
#include "io/dataset.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/testing/input_error.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;

using testing::InputErrorOf;

class DatasetIndexTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    base_ = ::testing::TempDir() + "/dataset_index_test_" + info->name();
    fs::remove_all(base_);
    fs::create_directories(base_);
  }
  void TearDown() override { fs::remove_all(base_); }

  /// Writes shard `index` of `count` into `dir` (created if missing), holding
  /// the episodes first .. first + n - 1 of family `family`.
  std::string WriteShardOf(const std::string& dir, int index, int count, uint64_t first, int n,
                           const std::string& family = "default") const {
    fs::create_directories(dir);
    ShardInfo info;
    info.family = family;
    info.shard_index = index;
    info.shard_count = count;
    info.first_episode = first;
    info.episodes_total = 100;
    std::vector<Episode> episodes(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      Episode& e = episodes[static_cast<size_t>(i)];
      e.index = first + static_cast<uint64_t>(i);
      e.seed = 1000 + e.index;
      e.content_hash = ContentHash(e);
    }
    const std::string path = dir + "/" + ShardFileName(index, count);
    WriteShard(path, info, episodes);
    return path;
  }

  std::string base_;
};

TEST_F(DatasetIndexTest, MissingDirectoryIsRefused) {
  const std::string dir = base_ + "/nothing";
  EXPECT_EQ(InputErrorOf([&] { OpenDatasets({dir}); }),
            dir + ": directory = (missing), must be a dataset directory");
}

TEST_F(DatasetIndexTest, FileInsteadOfDirectoryIsRefused) {
  // A shard file given where its directory belongs.
  const std::string shard = WriteShardOf(base_ + "/data", 0, 1, 0, 2);
  EXPECT_EQ(InputErrorOf([&] { OpenDatasets({shard}); }),
            shard + ": directory = (not a directory), must be a dataset directory");
}

TEST_F(DatasetIndexTest, DirectoryWithoutCompleteShardIsRefused) {
  // What a killed run and other tools leave: temporaries, near-miss names, a
  // directory with a shard's name. None of them is a complete shard.
  const std::string dir = base_ + "/killed";
  fs::create_directories(dir + "/shard-00002-of-00004.h5");
  for (const char* name :
       {".tmp-4242-shard-00000-of-00004.h5", "shard-1-of-4.h5", "shard-00003-of-00004.h5.bak",
        "shard-00001-of-00004.h5.tmp", "xshard-00003-of-00004.h5", "notes.txt"}) {
    std::ofstream(dir + "/" + name) << "x";
  }
  EXPECT_EQ(InputErrorOf([&] { OpenDatasets({dir}); }),
            dir + ": shards = (none), must hold at least one complete shard-*-of-*.h5");
  fs::create_directories(base_ + "/empty");
  EXPECT_EQ(InputErrorOf([&] { OpenDatasets({base_ + "/empty"}); }),
            base_ + "/empty: shards = (none), must hold at least one complete shard-*-of-*.h5");
}

TEST_F(DatasetIndexTest, EveryDirectoryIsCheckedBeforeAnyShardIsRead) {
  // The first directory's shard is not HDF5, so reading it would fail; the
  // second directory is missing, and that is what the index reports.
  const std::string damaged = base_ + "/damaged";
  fs::create_directories(damaged);
  std::ofstream(damaged + "/" + ShardFileName(0, 1)) << "not a shard";
  EXPECT_EQ(InputErrorOf([&] {
              OpenDatasets({damaged, base_ + "/missing"});
            }),
            base_ + "/missing: directory = (missing), must be a dataset directory");
  // Alone, the damaged shard is refused as ReadShardSummary refuses it.
  const std::string alone = InputErrorOf([&] { OpenDatasets({damaged}); });
  EXPECT_EQ(alone, InputErrorOf([&] { ReadShardSummary(damaged + "/" + ShardFileName(0, 1)); }));
  EXPECT_EQ(alone.rfind(damaged + "/" + ShardFileName(0, 1) + ": ", 0), 0u) << alone;
}

TEST_F(DatasetIndexTest, ShardsAreOrderedByIndex) {
  // Written out of order (10, 2, 0), so the order the directory lists them
  // in need not be theirs, with a temporary of shard 1 beside them.
  const std::string dir = base_ + "/data";
  WriteShardOf(dir, 10, 12, 50, 2);
  WriteShardOf(dir, 2, 12, 10, 3);
  WriteShardOf(dir, 0, 12, 0, 1);
  std::ofstream(dir + "/.tmp-7-" + ShardFileName(1, 12)) << "x";

  const DatasetIndex index = OpenDatasets({dir});
  EXPECT_EQ(index.dirs, std::vector<std::string>{dir});
  ASSERT_EQ(index.shards.size(), 3u);
  const std::vector<std::string> want = {dir + "/" + ShardFileName(0, 12),
                                         dir + "/" + ShardFileName(2, 12),
                                         dir + "/" + ShardFileName(10, 12)};
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(index.shards[s].path, want[s]);
    EXPECT_EQ(index.shards[s].dir, dir);
  }
  EXPECT_EQ(index.shards[1].info.shard_index, 2);
  EXPECT_EQ(index.shards[1].info.first_episode, 10u);
  ASSERT_EQ(index.shards[1].episodes.size(), 3u);
  EXPECT_EQ(index.shards[1].episodes[2].index, 12u);
  EXPECT_EQ(index.shards[1].episodes[2].seed, 1012u);

  // Entries: shard by shard, then as stored.
  std::vector<uint64_t> episodes;
  for (const DatasetIndex::Entry& e : index.entries) {
    episodes.push_back(e.episode);
    EXPECT_EQ(index.summary(e).index, e.episode);
  }
  EXPECT_EQ(episodes, (std::vector<uint64_t>{0, 10, 11, 12, 50, 51}));
  EXPECT_EQ(index.entries[3].shard, 1u);
  EXPECT_EQ(index.entries[3].position, 2u);
}

TEST_F(DatasetIndexTest, SeveralDirectoriesKeepTheirOrder) {
  // Given b before a: b's shards come first, each tagged with its directory
  // as given; episode indices repeat across datasets and are kept.
  const std::string a = base_ + "/a", b = base_ + "/b/";
  WriteShardOf(a, 0, 1, 0, 2, "sparse");
  WriteShardOf(b, 1, 2, 3, 2, "high_clutter");
  WriteShardOf(b, 0, 2, 0, 3, "high_clutter");

  const DatasetIndex index = OpenDatasets({b, a});
  EXPECT_EQ(index.dirs, (std::vector<std::string>{b, a}));
  ASSERT_EQ(index.shards.size(), 3u);
  EXPECT_EQ(index.shards[0].dir, b);
  EXPECT_EQ(index.shards[0].info.shard_index, 0);
  EXPECT_EQ(index.shards[1].dir, b);
  EXPECT_EQ(index.shards[1].info.shard_index, 1);
  EXPECT_EQ(index.shards[2].dir, a);
  EXPECT_EQ(index.shards[2].info.family, "sparse");
  std::vector<uint64_t> episodes;
  std::vector<size_t> shards;
  for (const DatasetIndex::Entry& e : index.entries) {
    episodes.push_back(e.episode);
    shards.push_back(e.shard);
  }
  EXPECT_EQ(episodes, (std::vector<uint64_t>{0, 1, 2, 3, 4, 0, 1}));
  EXPECT_EQ(shards, (std::vector<size_t>{0, 0, 0, 1, 1, 2, 2}));

  const std::vector<ShardVersion> versions = index.versions();
  ASSERT_EQ(versions.size(), 3u);
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(versions[s].dir, index.shards[s].dir);
    EXPECT_EQ(versions[s].shard, index.shards[s].path);
    EXPECT_EQ(versions[s].data_version, kDataVersion);
  }

  // A directory given twice is indexed twice (the caller decides whether that is allowed).
  EXPECT_EQ(OpenDatasets({a, a}).entries.size(), 4u);
  EXPECT_TRUE(OpenDatasets({}).shards.empty());
}

}  // namespace
}  // namespace stowsim::io
