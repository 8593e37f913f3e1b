// `stowsim train` data-parallel over processes on loopback (model/distributed.h,
// docs/training.md): the same loss curve as one process with the same global
// batch, the same weights on every rank, identical checkpoints for repeated
// runs, a lost rank named by the survivor, and bad rendezvous arguments refused.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model/checkpoint.h"
#include "model/method.h"
#include "model/trainer.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ReadBytes;
using testing::RunStowsim;

/// `stowsim <args>` started in the background, stdout and stderr to `log`.
pid_t Spawn(const std::string& args, const std::string& log) {
  const std::string cmd =
      "exec " + std::string(STOWSIM_BINARY_DIR) + "/apps/stowsim " + args + " >" + log + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// Waits for `pid` at most `limit_s` (then kills it and returns -1); its exit code.
int WaitFor(pid_t pid, double limit_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// log.csv as rows of numbers (the header dropped).
std::vector<std::vector<double>> ReadLog(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(std::strtod(f.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

/// The "weights digest" each epoch line of a rank's output names.
std::vector<std::string> Digests(const std::string& text) {
  std::vector<std::string> out;
  const std::regex re("weights digest ([0-9a-f]{16})");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

class TrainDistributedTest : public ::testing::Test {
 protected:
  /// An 8-episode dataset in a directory of this test's own (CTest runs the
  /// tests of a file in parallel).
  void SetUp() override {
    base_ = ::testing::TempDir() + "/train_dist_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(base_);
    fs::create_directories(base_);
    const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
    const auto gen = RunStowsim("generate --config " + sparse +
                                " --episodes 8 --seed 4 --quiet --no-replay --out " + data());
    ASSERT_EQ(gen.exit_code, 0) << gen.out;
  }

  std::string data() const { return base_ + "/data"; }

  /// Trains `method` with `ranks` processes on a FileStore (1: a plain
  /// run); returns every rank's output. --batch 3 splits 2 + 1 between two
  /// ranks with the last batch of the 7 training episodes 1 + 0.
  std::vector<std::string> Train(const std::string& method, int ranks, const std::string& out,
                                 const std::string& extra = "") {
    const std::string args = "train --method " + method + " --data " + data() + " --out " + out +
                             " --epochs 2 --batch 3 --threads 1 --seed 1 --val-fraction 0.15 "
                             "--quiet" +
                             extra;
    std::vector<pid_t> pids;
    std::vector<std::string> logs;
    const std::string rdv = out + ".rendezvous";
    for (int r = 0; r < ranks; ++r) {
      logs.push_back(out + ".rank" + std::to_string(r) + ".log");
      const std::string dist = ranks == 1 ? ""
                                          : " --world-size " + std::to_string(ranks) + " --rank " +
                                                std::to_string(r) + " --rendezvous file://" + rdv;
      pids.push_back(Spawn(args + dist, logs.back()));
    }
    std::vector<std::string> outputs;
    for (int r = 0; r < ranks; ++r) {
      const int code = WaitFor(pids[static_cast<size_t>(r)], 300);
      outputs.push_back(ReadBytes(logs[static_cast<size_t>(r)]));
      EXPECT_EQ(code, 0) << "rank " << r << ": " << outputs.back();
    }
    return outputs;
  }

  std::string base_;
};

TEST_F(TrainDistributedTest, TwoRanksGiveTheLossCurveOfOneProcessWithTheSameGlobalBatch) {
  // VulcanVoxel weights each rank by its masked channels, the flow methods
  // by samples and draw the global batch's noise (both exercised here).
  for (const std::string method : {"vulcanvoxel", "voxel-fm-pose"}) {
    const std::string one = base_ + "/" + method + "_one", two = base_ + "/" + method + "_two";
    Train(method, 1, one);
    const std::vector<std::string> ranks = Train(method, 2, two);
    const auto a = ReadLog(one + "/log.csv"), b = ReadLog(two + "/log.csv");
    ASSERT_EQ(a.size(), 2u) << method;
    ASSERT_EQ(b.size(), 2u) << method;
    for (size_t e = 0; e < 2; ++e) {
      // Columns 1..4: train loss, val loss, val Dice, val IoU (NaN for the
      // baselines); log.csv prints 6 significant digits. The two runs differ
      // by float rounding only (sums in another order): the losses by 1e-4
      // relative. Dice and IoU count voxels thresholded at 0.5, so that
      // rounding can flip a voxel across the threshold and move them in
      // steps (0.5 % measured on this data in epoch 2); 2 % relative still
      // catches a rank whose share is missing from the counts.
      for (size_t c = 1; c <= 4; ++c) {
        if (std::isnan(a[e][c])) {
          EXPECT_TRUE(std::isnan(b[e][c])) << method << " epoch " << e + 1 << " column " << c;
          continue;
        }
        const double relative = c <= 2 ? 1e-4 : 2e-2;
        EXPECT_NEAR(b[e][c], a[e][c], relative * std::abs(a[e][c]) + 1e-6)
            << method << " epoch " << e + 1 << " column " << c;
      }
    }
    // Every rank checked the others' weights after each epoch and printed the digest.
    const auto d0 = Digests(ranks[0]), d1 = Digests(ranks[1]);
    ASSERT_EQ(d0.size(), 2u) << ranks[0];
    EXPECT_EQ(d0, d1) << "the ranks' weights differ";
    // Rank 0 alone wrote the run; its checkpoint holds the weights every rank had.
    const auto m = model::MakeMethodModel(
        method == "vulcanvoxel" ? model::MethodId::kVulcanVoxel : model::MethodId::kVoxelFmPose, 0);
    model::LoadCheckpoint(model::CheckpointPath(two), m->weights(), m->Descriptor());
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(model::WeightsDigest(m->weights())));
    EXPECT_EQ(hex, d0.back()) << method;
  }
}

TEST_F(TrainDistributedTest, RepeatedTwoRankRunsGiveIdenticalCheckpoints) {
  const std::string a = base_ + "/a", b = base_ + "/b";
  Train("vulcanvoxel", 2, a);
  Train("vulcanvoxel", 2, b);
  // Weights and Adam state bit for bit (the checkpoints' history also holds
  // each epoch's samples/s, which is timing and differs).
  auto load = [](const std::string& dir, torch::optim::Adam** adam_out,
                 std::unique_ptr<torch::optim::Adam>* keep) {
    auto m = model::MakeMethodModel(model::MethodId::kVulcanVoxel, 0);
    *keep = std::make_unique<torch::optim::Adam>(m->weights().parameters());
    model::LoadCheckpoint(model::CheckpointPath(dir), m->weights(), m->Descriptor(), keep->get());
    *adam_out = keep->get();
    return m;
  };
  std::unique_ptr<torch::optim::Adam> keep_a, keep_b;
  torch::optim::Adam *adam_a = nullptr, *adam_b = nullptr;
  const auto ma = load(a, &adam_a, &keep_a), mb = load(b, &adam_b, &keep_b);
  EXPECT_EQ(model::WeightsDigest(ma->weights()), model::WeightsDigest(mb->weights()));
  const auto pa = ma->weights().parameters(), pb = mb->weights().parameters();
  ASSERT_EQ(pa.size(), pb.size());
  size_t states = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    const auto key = [](const torch::Tensor& p) {
      return c10::guts::to_string(p.unsafeGetTensorImpl());
    };
    const auto ia = adam_a->state().find(key(pa[i])), ib = adam_b->state().find(key(pb[i]));
    ASSERT_EQ(ia == adam_a->state().end(), ib == adam_b->state().end()) << "parameter " << i;
    if (ia == adam_a->state().end()) continue;
    const auto& sa = static_cast<const torch::optim::AdamParamState&>(*ia->second);
    const auto& sb = static_cast<const torch::optim::AdamParamState&>(*ib->second);
    EXPECT_EQ(sa.step(), sb.step());
    EXPECT_TRUE(torch::equal(sa.exp_avg(), sb.exp_avg())) << "parameter " << i;
    EXPECT_TRUE(torch::equal(sa.exp_avg_sq(), sb.exp_avg_sq())) << "parameter " << i;
    ++states;
  }
  EXPECT_EQ(states, pa.size()) << "every parameter has Adam state after 2 epochs";
}

TEST_F(TrainDistributedTest, KillingARankMakesTheOtherExitNamingIt) {
  const std::string out = base_ + "/run", rdv = base_ + "/rendezvous";
  const std::string args = "train --data " + data() + " --out " + out +
                           " --epochs 1000 --batch 2 --threads 1 --seed 1 --quiet --world-size 2 "
                           "--timeout 20 --rendezvous file://" +
                           rdv;
  const pid_t r0 = Spawn(args + " --rank 0", base_ + "/r0.log");
  const pid_t r1 = Spawn(args + " --rank 1", base_ + "/r1.log");
  // Kill rank 1 (no cleanup) once both have finished an epoch together.
  bool trained = false;
  for (int i = 0; i < 3000 && !trained; ++i) {
    trained = !Digests(ReadBytes(base_ + "/r1.log")).empty();
    if (!trained) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(r1, SIGKILL);
  waitpid(r1, nullptr, 0);
  ASSERT_TRUE(trained) << ReadBytes(base_ + "/r0.log");
  // Rank 0 notices at its next all-reduce; bounded by --timeout either way.
  const int code = WaitFor(r0, 120);
  const std::string log = ReadBytes(base_ + "/r0.log");
  EXPECT_NE(code, -1) << "rank 0 still ran 120 s after rank 1 died: " << log;
  EXPECT_EQ(code, 1) << log;
  EXPECT_THAT(log, HasSubstr("error: rank 0 of 2: lost rank 1 (pid " + std::to_string(r1) + ")"));
  // The killed group's rendezvous file is refused, not joined.
  const auto again = RunStowsim(args + " --rank 0");
  EXPECT_EQ(again.exit_code, 2) << again.out;
  EXPECT_THAT(again.err, HasSubstr("holds another group's keys"));
  // The run directory holds only complete checkpoints.
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(TrainDistributedTest, BadRendezvousArgumentsAreOneLineAndExitCode2) {
  const std::string train = "train --data " + data() + " --out " + base_ + "/run --quiet ";
  const struct {
    std::string args, says;
  } cases[] = {
      {"--world-size 2 --rank 2 --rendezvous tcp://127.0.0.1:29400",
       "command line: --rank = 2, must be in [0, 2)"},
      {"--world-size 2 --rank 0", "command line: --world-size = 2, more than one process needs"},
      {"--world-size 2 --rank 0 --rendezvous http://host:1",
       "--rendezvous = http://host:1, must be tcp://HOST:PORT or file:///PATH"},
      {"--world-size 2 --rank 0 --rendezvous tcp://host",
       "--rendezvous = tcp://host, must be tcp://HOST:PORT"},
      {"--world-size 2 --rank 0 --rendezvous tcp://host:70000",
       "the port must be an integer in [1, 65535]"},
      {"--world-size 2 --rank 0 --rendezvous file://relative/path",
       "a file rendezvous must be an absolute path"},
      {"--world-size 2 --rank 0 --rendezvous tcp://127.0.0.1:29400 --timeout 0",
       "--timeout = 0, must be > 0 seconds"},
      {"--world-size 4 --rank 0 --batch 2 --rendezvous tcp://127.0.0.1:29400",
       "--batch = 2, must be >= the world size (4)"},
  };
  for (const auto& c : cases) {
    const auto r = RunStowsim(train + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.out;
    EXPECT_THAT(r.err, HasSubstr(c.says)) << c.args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
  }
  // The environment torchrun and Slurm scripts set, named as such.
  setenv("WORLD_SIZE", "2", 1);
  setenv("RANK", "5", 1);
  const auto env = RunStowsim(train + "--rendezvous tcp://127.0.0.1:29400");
  setenv("RANK", "x", 1);
  const auto text = RunStowsim(train + "--rendezvous tcp://127.0.0.1:29400");
  unsetenv("WORLD_SIZE");
  unsetenv("RANK");
  EXPECT_EQ(env.exit_code, 2) << env.out;
  EXPECT_THAT(env.err, HasSubstr("environment: RANK = 5, must be in [0, 2)"));
  EXPECT_EQ(text.exit_code, 2) << text.out;
  EXPECT_THAT(text.err, HasSubstr("environment: RANK = \"x\", must be an integer"));
}

}  // namespace
}  // namespace stowsim
