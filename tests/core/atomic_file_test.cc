// Atomic output: a file appears under its final name only when complete, and
// a failed write leaves neither the file nor its temporary behind.

#include "core/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace stowsim {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stowsim_atomic_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> Files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
    return names;
  }
  static std::string Read(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

TEST_F(AtomicFileTest, TheFinalNameAppearsOnlyWhenTheWriteIsDone) {
  const std::string path = dir_ / "out.txt";
  WriteAtomically(path, [&](const std::string& tmp) {
    EXPECT_NE(tmp, path);
    EXPECT_EQ(fs::path(tmp).parent_path(), dir_);  // same directory: the rename is atomic
    std::ofstream(tmp) << "complete";
    EXPECT_FALSE(fs::exists(path));
  });
  EXPECT_EQ(Read(path), "complete");
  EXPECT_EQ(Files(), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const std::string path = dir_ / "out.txt";
  WriteTextAtomically(path, "old");
  EXPECT_THROW(WriteAtomically(path,
                               [](const std::string& tmp) {
                                 std::ofstream(tmp) << "half";
                                 throw std::runtime_error("disk full");
                               }),
               std::runtime_error);
  EXPECT_EQ(Read(path), "old");
  EXPECT_EQ(Files(), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, AnUncommittedFileIsRemovedAndACommittedOneReplacesTheOld) {
  const std::string path = dir_ / "shard.h5";
  {
    AtomicFile file(path);
    std::ofstream(file.tmp_path()) << "partial";
  }
  EXPECT_TRUE(Files().empty());
  WriteTextAtomically(path, "old");
  {
    AtomicFile file(path);
    std::ofstream(file.tmp_path()) << "new";
    file.Commit();
  }
  EXPECT_EQ(Read(path), "new");
  EXPECT_EQ(Files(), std::vector<std::string>{"shard.h5"});
}

TEST_F(AtomicFileTest, CommittingNothingThrows) {
  AtomicFile file(dir_ / "never.txt");
  EXPECT_ANY_THROW(file.Commit());
  EXPECT_FALSE(fs::exists(dir_ / "never.txt"));
}

}  // namespace
}  // namespace stowsim
