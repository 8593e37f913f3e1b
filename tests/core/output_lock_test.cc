// The output lock (core/output_lock.h): one holder per folder, a second one
// refused naming the holder, a lock left by a killed process taken over, one
// written on another host reported and left alone.
#include "core/output_lock.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace stowsim {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_output_lock_test" / name;
  fs::remove_all(dir);
  return dir.string();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string RefusalOf(const std::string& dir) {
  try {
    OutputLock lock(dir, "train");
  } catch (const OutputLockHeld& e) {
    return e.what();
  }
  return "(taken)";
}

TEST(OutputLockTest, HoldsTheFolderWithItsHolderNamedAndRemovesTheFileWhenDone) {
  const std::string dir = FreshDir("free");
  const std::string file = dir + "/" + kOutputLockName;
  {
    const OutputLock lock(dir, "generate");
    EXPECT_EQ(lock.path(), file);
    EXPECT_EQ(Slurp(file), HostName() + " " + std::to_string(getpid()) + " generate\n");
  }
  EXPECT_FALSE(fs::exists(file));
  const OutputLock again(dir, "generate");  // free again
}

TEST(OutputLockTest, ASecondRunOnTheFolderRefusesNamingTheLockAndItsHolder) {
  const std::string dir = FreshDir("held");
  const OutputLock first(dir, "generate");
  EXPECT_EQ(RefusalOf(dir), dir + "/.stowsim.lock: held by pid " + std::to_string(getpid()) +
                                " on " + HostName() +
                                " (`stowsim generate`): another run writes into " + dir +
                                "; wait for it to finish, or use another folder");
  EXPECT_EQ(Slurp(first.path()), HostName() + " " + std::to_string(getpid()) + " generate\n");
}

TEST(OutputLockTest, ALockOfAKilledProcessIsTakenOverAndOneOfALiveOneIsNot) {
  const std::string dir = FreshDir("killed");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // holds the lock until killed
    const OutputLock lock(dir, "generate");
    const char byte = 1;
    (void)!write(ready[1], &byte, 1);
    for (;;) pause();
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  EXPECT_EQ(RefusalOf(dir), dir + "/.stowsim.lock: held by pid " + std::to_string(child) + " on " +
                                HostName() + " (`stowsim generate`): another run writes into " +
                                dir + "; wait for it to finish, or use another folder");
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // Its lock file is left behind, naming it; nobody holds the flock now.
  const std::string file = dir + "/" + kOutputLockName;
  EXPECT_EQ(Slurp(file), HostName() + " " + std::to_string(child) + " generate\n");
  const OutputLock taken(dir, "train");
  EXPECT_EQ(Slurp(file), HostName() + " " + std::to_string(getpid()) + " train\n");
}

TEST(OutputLockTest, ALockFileOfAnotherHostIsReportedAndLeftAlone) {
  const std::string dir = FreshDir("other_host");
  fs::create_directories(dir);
  const std::string file = dir + "/" + kOutputLockName;
  std::ofstream(file) << "node-17.cluster.example 4242 train --method vv\n";
  EXPECT_EQ(RefusalOf(dir), dir +
                                "/.stowsim.lock: held by pid 4242 on node-17.cluster.example "
                                "(`stowsim train --method vv`), another host: that run may still "
                                "write into " +
                                dir + "; remove the file once it is over");
  EXPECT_EQ(Slurp(file), "node-17.cluster.example 4242 train --method vv\n");
}

}  // namespace
}  // namespace stowsim
