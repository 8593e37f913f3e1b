// The seeded SIGKILL sweep of every stowsim command that writes
// (docs/reliability.md). Each writer runs once whole under the fault shim
// (tests/faults/fault_shim.cc) in count mode: that run's files are the
// reference, and it counts the K calls by which the run changed files (writes
// to regular files, renames). Then, for each of STOWSIM_KILL_POINTS kill points
// n drawn from [1, K] with a seed of the writer's name (CI: 1 per writer; the
// slow-labelled sweep: 20), the writer runs again from the same start and is
// killed (SIGKILL) at its n-th such call. Each file it left under a final name
// must be the file of an uninterrupted run, the reference's or, for a writer
// whose output grows in steps (a shard, an epoch), that of a shorter
// uninterrupted run (`stages`); temporaries and its lock file are what look
// incomplete. Rerun as a user would, the same command must exit 0 and leave
// exactly the reference's files: no temporary and no lock.
//
// Files that two uninterrupted runs do not write alike are compared by what
// they must share: a checkpoint by its weights, optimizer state and training
// history without the measured samples/s, log.csv by every column but
// samples/s.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/output_lock.h"
#include "io/predictions.h"
#include "model/checkpoint.h"
#include "model/method.h"
#include "tests/faults/fault_files.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using testing::FilesBelow;
using testing::ReadBytes;

std::string Root(const std::string& relative) {
  return std::string(STOWSIM_SOURCE_ROOT) + "/" + relative;
}

/// How a run of the program ended.
struct Outcome {
  bool killed = false;  ///< by SIGKILL
  int exit_code = -1;   ///< when it exited
  std::string log;      ///< stdout and stderr
};

/// Starts `stowsim <args>` (split at spaces; no quoting) with the fault shim
/// preloaded and STOWSIM_FAULT=`fault` ("" for none), its stdout and stderr
/// into `log_path`; returns its pid.
pid_t StartWithShim(const std::string& args, const std::string& fault,
                    const std::string& log_path) {
  std::vector<std::string> argv{std::string(STOWSIM_BINARY_DIR) + "/apps/stowsim"};
  std::istringstream words(args);
  for (std::string w; words >> w;) argv.push_back(w);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    setenv("LD_PRELOAD", STOWSIM_FAULT_SHIM, 1);
    if (fault.empty()) {
      unsetenv("STOWSIM_FAULT");
    } else {
      setenv("STOWSIM_FAULT", fault.c_str(), 1);
    }
    std::vector<char*> raw;
    for (std::string& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    execv(raw[0], raw.data());
    _exit(127);
  }
  return pid;
}

/// Waits for the run StartWithShim started with `log_path`.
Outcome WaitFor(pid_t pid, const std::string& log_path) {
  int status = 0;
  waitpid(pid, &status, 0);
  Outcome run;
  run.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.log = ReadBytes(log_path);
  return run;
}

/// StartWithShim, then WaitFor.
Outcome RunWithShim(const std::string& args, const std::string& fault,
                    const std::string& log_path) {
  return WaitFor(StartWithShim(args, fault, log_path), log_path);
}

/// log.csv without its last column (samples/s, measured).
std::string WithoutLastColumn(const std::string& csv) {
  std::istringstream in(csv);
  std::string kept;
  for (std::string line; std::getline(in, line);) kept += line.substr(0, line.rfind(',')) + "\n";
  return kept;
}

/// A checkpoint loaded: its network, optimizer state and meta.
struct Loaded {
  std::unique_ptr<model::MethodModel> net;
  std::unique_ptr<torch::optim::Adam> optimizer;
  model::CheckpointMeta meta;
};

Loaded Load(const std::string& path) {
  Loaded l;
  l.net = model::MakeMethodModel(model::CheckpointMethod(path).id, 0);
  l.optimizer = std::make_unique<torch::optim::Adam>(l.net->weights().parameters());
  l.meta = model::LoadCheckpoint(path, l.net->weights(), l.net->Descriptor(), l.optimizer.get());
  return l;
}

/// The Adam state of `p` in `o` (null when it has none yet).
const torch::optim::AdamParamState* StateOf(const torch::optim::Adam& o, const at::Tensor& p) {
  const auto it = o.state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
  return it == o.state().end() ? nullptr
                               : static_cast<const torch::optim::AdamParamState*>(it->second.get());
}

/// Whether two checkpoints hold the same weights, buffers, optimizer state and
/// meta, the measured samples/s aside (libtorch's archives differ in bytes).
bool SameCheckpoint(const std::string& a, const std::string& b) {
  const Loaded x = Load(a), y = Load(b);
  model::CheckpointMeta mx = x.meta, my = y.meta;
  for (model::EpochStats& e : mx.history) e.samples_per_s = 0;
  for (model::EpochStats& e : my.history) e.samples_per_s = 0;
  if (model::HistoryCsv(mx.history) != model::HistoryCsv(my.history) ||
      mx.epochs_done != my.epochs_done || mx.seed != my.seed || mx.batch != my.batch ||
      mx.lr != my.lr || mx.val_fraction != my.val_fraction || mx.weights_only != my.weights_only) {
    return false;
  }
  const auto px = x.net->weights().parameters(), py = y.net->weights().parameters();
  const auto bx = x.net->weights().buffers(), by = y.net->weights().buffers();
  if (px.size() != py.size() || bx.size() != by.size()) return false;
  for (size_t i = 0; i < bx.size(); ++i) {
    if (!torch::equal(bx[i], by[i])) return false;
  }
  for (size_t i = 0; i < px.size(); ++i) {
    if (!torch::equal(px[i], py[i])) return false;
    const torch::optim::AdamParamState* sx = StateOf(*x.optimizer, px[i]);
    const torch::optim::AdamParamState* sy = StateOf(*y.optimizer, py[i]);
    if ((sx == nullptr) != (sy == nullptr)) return false;
    if (sx != nullptr && (sx->step() != sy->step() || !torch::equal(sx->exp_avg(), sy->exp_avg()) ||
                          !torch::equal(sx->exp_avg_sq(), sy->exp_avg_sq()))) {
      return false;
    }
  }
  return true;
}

/// Whether two prediction files hold the same, the measured inference time
/// aside: each is read and written again without it.
bool SamePredictions(const std::string& a, const std::string& b, const std::string& scratch) {
  io::PredictionFile x = io::ReadPredictions(a), y = io::ReadPredictions(b);
  x.inference_ms = y.inference_ms = std::numeric_limits<double>::quiet_NaN();
  io::WritePredictions(scratch + "/a.h5", x);
  io::WritePredictions(scratch + "/b.h5", y);
  return ReadBytes(scratch + "/a.h5") == ReadBytes(scratch + "/b.h5");
}

/// Whether the file `a` is what `b` is, by the rule of its kind.
bool SameFile(const std::string& a, const std::string& b) {
  const std::string name = fs::path(a).filename().string();
  if (name == "checkpoint.vvckpt") return SameCheckpoint(a, b);
  if (name == "log.csv") return WithoutLastColumn(ReadBytes(a)) == WithoutLastColumn(ReadBytes(b));
  if (name == "pred.h5")
    return SamePredictions(a, b, fs::path(a).parent_path().parent_path().string());
  return ReadBytes(a) == ReadBytes(b);
}

/// One command that writes.
struct Writer {
  std::string name;
  /// Puts the run's inputs under `out`, which exists and is empty.
  std::function<void(const std::string& out)> prepare;
  /// The command line (after `stowsim`), writing under `out`.
  std::function<std::string(const std::string& out)> args;
  /// Shorter uninterrupted runs whose files a killed run may leave too ("":
  /// the prepared inputs themselves, for a writer that rewrites them).
  std::vector<std::function<std::string(const std::string& out)>> stages;
};

/// The inputs the writers share, made once: a 2-episode sparse dataset with
/// perception, the same without, a 1-epoch model and its predictions.
class KillSweepTest : public ::testing::TestWithParam<std::string> {
 protected:
  /// One folder per process: the one-point and the full sweep may run at once.
  static std::string base() {
    return ::testing::TempDir() + "/stowsim_kill_sweep_" + std::to_string(getpid());
  }
  static std::string data() { return base() + "/inputs/data"; }
  static std::string raw() { return base() + "/inputs/raw"; }
  static std::string model() { return base() + "/inputs/run"; }
  static std::string pred() { return base() + "/inputs/pred.h5"; }

  static void SetUpTestSuite() {
    fs::remove_all(base());
    const std::string sparse = Root("scenes/sparse.yaml");
    const std::string gen = "generate --config " + sparse + " --episodes 2 --seed 3 --quiet";
    for (const std::string& args :
         {gen + " --no-replay --out " + data(), gen + " --no-replay --no-perception --out " + raw(),
          "train --data " + data() + " --out " + model() +
              " --epochs 1 --batch 2 --threads 1 --seed 1 --val-fraction 0 --quiet",
          "predict --model " + model() + " --data " + data() + " --out " + pred() +
              " --threads 1 --quiet"}) {
      const testing::StowsimResult r = testing::RunStowsim(args);
      ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.out;
    }
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(base(), ignored);
  }

  static Writer Find(const std::string& name);

  /// STOWSIM_KILL_POINTS (default 1).
  static int Points() {
    const char* s = std::getenv("STOWSIM_KILL_POINTS");
    return s == nullptr ? 1 : std::max(1, std::atoi(s));
  }
};

Writer KillSweepTest::Find(const std::string& name) {
  const std::string sparse = Root("scenes/sparse.yaml");
  const auto nothing = [](const std::string&) {};
  const auto copy_raw = [](const std::string& out) {
    fs::copy(raw(), out + "/data", fs::copy_options::recursive);
  };
  const auto train = [](int epochs) {
    return [epochs](const std::string& out) {
      return "train --data " + data() + " --out " + out + "/run --epochs " +
             std::to_string(epochs) + " --batch 2 --threads 1 --seed 1 --val-fraction 0 --quiet";
    };
  };
  const auto distill = [](int epochs) {
    return [epochs](const std::string& out) {
      return "distill --teacher " + model() + " --data " + data() + " --out " + out +
             "/student --epochs " + std::to_string(epochs) +
             " --batch 2 --threads 1 --val-fraction 0 --quiet";
    };
  };
  const std::vector<Writer> writers = {
      {"generate",
       nothing,
       [sparse](const std::string& out) {
         return "generate --config " + sparse +
                " --episodes 4 --episodes-per-shard 2 --seed 3 --quiet --out " + out + "/data";
       },
       {}},
      {"voxelize",
       copy_raw,
       [](const std::string& out) { return "voxelize --data " + out + "/data"; },
       {[](const std::string&) { return std::string(); }}},
      {"train", nothing, train(2), {train(1)}},
      {"distill", nothing, distill(2), {distill(1)}},
      {"predict",
       nothing,
       [](const std::string& out) {
         return "predict --model " + model() + " --data " + data() + " --out " + out +
                "/pred.h5 --threads 1 --quiet";
       },
       {}},
      {"evaluate",
       nothing,
       [](const std::string& out) {
         return "evaluate --data " + data() + " --pred " + pred() + " --out " + out +
                "/report --threads 1 --no-replay --quiet";
       },
       {}},
      {"replay",
       nothing,
       [](const std::string& out) {
         return "replay --data " + data() + " --pred " + pred() + " --out " + out +
                "/replay.csv --threads 1";
       },
       {}},
      {"export-model",
       nothing,
       [](const std::string& out) {
         return "export-model " + model() + " --out " + out + "/model";
       },
       {}},
      {"export-episode",
       nothing,
       [](const std::string& out) {
         return "export-episode --data " + data() + " --episode 1 --out " + out + "/episode";
       },
       {}},
  };
  for (const Writer& w : writers) {
    if (w.name == name) return w;
  }
  throw std::logic_error("no writer " + name);
}

/// Every run of a writer happens in `work` (so that files naming their own
/// paths compare equal): Fresh empties it, prepares the inputs and runs
/// `args(work + "/out")` (nothing when it gives ""), with `fault` as
/// RunWithShim; Keep then moves what the run left to `dir`.
Outcome Fresh(const Writer& w, const std::function<std::string(const std::string&)>& args,
              const std::string& work, const std::string& fault) {
  fs::remove_all(work);
  fs::create_directories(work + "/out");
  w.prepare(work + "/out");
  const std::string line = args(work + "/out");
  if (line.empty()) return Outcome{false, 0, ""};
  return RunWithShim(line, fault, work + "/log.txt");
}
void Keep(const std::string& work, const std::string& dir) {
  fs::remove_all(dir);
  fs::rename(work, dir);
}

/// What the uninterrupted runs of a writer leave, made in `root`.
struct Reference {
  long long calls = 0;                  ///< calls that change files, in the whole run
  std::string dir;                      ///< the whole run's output
  std::vector<std::string> files;       ///< below `dir`
  std::vector<std::string> stage_dirs;  ///< `dir` and the shorter runs' outputs
};

/// Runs the writer whole (counting) and its stages, each from a fresh start.
Reference MakeReference(const Writer& w, const std::string& root) {
  const std::string work = root + "/work";
  Reference r;
  const Outcome whole = Fresh(w, w.args, work, "count:" + root + "/count.txt");
  EXPECT_EQ(whole.exit_code, 0) << whole.log;
  r.calls = std::atoll(ReadBytes(root + "/count.txt").c_str());
  EXPECT_GT(r.calls, 0) << "the shim saw no write";
  Keep(work, root + "/reference");
  r.dir = root + "/reference/out";
  r.files = FilesBelow(r.dir);
  r.stage_dirs = {r.dir};
  for (size_t s = 0; s < w.stages.size(); ++s) {
    const Outcome stage = Fresh(w, w.stages[s], work, "");
    EXPECT_EQ(stage.exit_code, 0) << stage.log;
    Keep(work, root + "/stage" + std::to_string(s));
    r.stage_dirs.push_back(root + "/stage" + std::to_string(s) + "/out");
  }
  return r;
}

TEST_P(KillSweepTest, AKilledRunLeavesNothingThatLooksCompleteAndARerunEndsAsAWholeRun) {
  const Writer w = Find(GetParam());
  const std::string root = base() + "/" + w.name;
  const Reference r = MakeReference(w, root);
  ASSERT_FALSE(HasFailure());

  const std::set<long long> points = testing::KillPoints(w.name, Points(), r.calls);

  const std::string work = root + "/work", out = work + "/out";
  int incomplete = 0;
  for (const long long n : points) {
    SCOPED_TRACE(w.name + " killed at call " + std::to_string(n) + " of " +
                 std::to_string(r.calls));
    const Outcome killed = Fresh(w, w.args, work, "kill:" + std::to_string(n));
    ASSERT_TRUE(killed.killed) << "exit code " << killed.exit_code << "\n" << killed.log;
    incomplete += testing::ExpectOnlyFilesOf(out, r.stage_dirs, SameFile) > 0;
    const Outcome rerun = RunWithShim(w.args(out), "", work + "/rerun.txt");
    ASSERT_EQ(rerun.exit_code, 0) << rerun.log;
    EXPECT_EQ(FilesBelow(out), r.files) << "the rerun's files";
    for (const std::string& file : FilesBelow(out)) {
      if (!fs::exists(r.dir + "/" + file)) continue;
      EXPECT_TRUE(SameFile(out + "/" + file, r.dir + "/" + file))
          << file << " differs from the uninterrupted run's";
    }
  }
  // The sweep's record (docs/reliability.md).
  std::printf(
      "kill sweep: %s: %lld calls change files; killed at %zu of them, seed-drawn; %d "
      "left a temporary or a lock\n",
      w.name.c_str(), r.calls, points.size(), incomplete);
}

/// The lines of `log` that start with "error:".
std::vector<std::string> ErrorLines(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("error:", 0) == 0) lines.push_back(line);
  }
  return lines;
}

TEST_P(KillSweepTest, AFullDiskFailsWithOneLineNamingTheFileAndLeavesNoTemporary) {
  const Writer w = Find(GetParam());
  const std::string root = base() + "/" + w.name + "_full";
  const Reference r = MakeReference(w, root);
  ASSERT_FALSE(HasFailure());
  // The disk fills at the first write, and half-way through.
  const std::string work = root + "/work", out = work + "/out";
  for (const long long from : {1LL, (r.calls + 1) / 2}) {
    SCOPED_TRACE(w.name + ": writes fail from call " + std::to_string(from) + " of " +
                 std::to_string(r.calls));
    const Outcome full = Fresh(w, w.args, work, "enospc:" + std::to_string(from));
    EXPECT_FALSE(full.killed);
    EXPECT_EQ(full.exit_code, 1) << full.log;
    const std::vector<std::string> errors = ErrorLines(full.log);
    ASSERT_EQ(errors.size(), 1u) << full.log;
    EXPECT_THAT(errors[0], ::testing::StartsWith("error: cannot write " + out + "/"));
    EXPECT_THAT(errors[0], ::testing::HasSubstr("No space left on device"));
    EXPECT_THAT(errors[0], ::testing::Not(::testing::HasSubstr(".tmp-")));
    EXPECT_EQ(testing::ExpectOnlyFilesOf(out, r.stage_dirs, SameFile), 0)
        << "a temporary or a lock was left";
  }
}

/// Two `train` runs into one run directory: the second refuses, naming the
/// lock and the first's pid; the first finishes with the checkpoint of a run
/// alone.
TEST(CollideTest, ASecondTrainIntoOneRunDirectoryRefusesAndTheFirstFinishes) {
  const std::string root =
      ::testing::TempDir() + "/stowsim_train_twice_" + std::to_string(getpid());
  fs::remove_all(root);
  const std::string data = root + "/data";
  ASSERT_EQ(testing::RunStowsim("generate --config " + Root("scenes/sparse.yaml") +
                                " --episodes 2 --seed 3 --quiet --no-replay --out " + data)
                .exit_code,
            0);
  const std::string args = "train --data " + data +
                           " --epochs 3 --batch 2 --threads 1 --seed 1 --val-fraction 0 --quiet";
  ASSERT_EQ(testing::RunStowsim(args + " --out " + root + "/alone").exit_code, 0);
  const std::string run = root + "/run", lock = run + "/" + kOutputLockName;
  const pid_t first = StartWithShim(args + " --out " + run, "", root + "/first.txt");
  for (int i = 0; i < 6000 && ReadBytes(lock).empty(); ++i) usleep(5000);
  const testing::StowsimResult second = testing::RunStowsim(args + " --out " + run);
  const Outcome first_run = WaitFor(first, root + "/first.txt");
  ASSERT_EQ(first_run.exit_code, 0) << "the first run failed: " << first_run.log;
  if (second.exit_code == 0) GTEST_SKIP() << "the first run finished before the second started";
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_EQ(second.err, "error: " + lock + ": held by pid " + std::to_string(first) + " on " +
                            HostName() + " (`stowsim train`): another run writes into " + run +
                            "; wait for it to finish, or use another folder\n");
  EXPECT_TRUE(SameCheckpoint(run + "/checkpoint.vvckpt", root + "/alone/checkpoint.vvckpt"));
  EXPECT_FALSE(fs::exists(lock)) << "released when the first run ended";
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(Writers, KillSweepTest,
                         ::testing::Values("generate", "voxelize", "train", "distill", "predict",
                                           "evaluate", "replay", "export-model", "export-episode"),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace stowsim
