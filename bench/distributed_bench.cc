// Data-parallel training on this machine (model/distributed.h, docs/training.md):
// the trainer's steps/s at global batch 32 for one process with T threads and
// for R processes with T / R threads each over loopback (FileStore + Gloo),
// the all-reduce's share of a step, and the bare all-reduce of one step's
// gradients (every parameter of the method, float32) between R processes.
// Each configuration runs in forked children, so no libtorch thread pool of
// the parent is inherited. One JSON object per result (DESIGN.md §8).
//   build/bench/distributed_bench [--steps 8] [--threads 2] [--ranks 2]
//                                 [--method vulcanvoxel] [--allreduce-repeats 20]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/voxel_scene.h"
#include "model/distributed.h"
#include "model/heap.h"
#include "model/method.h"
#include "model/trainer.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;
namespace model = stowsim::model;

struct Config {
  int ranks = 1, threads = 2, steps = 8;
  model::MethodId method = model::MethodId::kVulcanVoxel;
  std::string dir;
};

/// What rank 0 measured, written to <dir>/result.txt as "steps_per_s allreduce_s_per_step".
void TrainChild(const Config& c, int rank) {
  std::vector<model::VoxelSample> samples;
  // One warm-up step (oneDNN primitives, the allocator) before the timed ones.
  for (int i = 0; i < 32 * (c.steps + 1); ++i) {
    samples.push_back(stowsim::bench::Scene(100 + static_cast<uint64_t>(i)));
    samples.back().episode = static_cast<uint64_t>(i);
  }
  const model::MemorySampleSource source(std::move(samples));
  model::TrainOptions o;
  o.out_dir = c.dir + "/run";
  o.epochs = 1;
  o.batch = 32;
  o.lr = 1e-3;
  o.threads = c.threads;
  o.seed = 1;
  o.val_fraction = 0;
  o.resume = false;
  o.method = c.method;
  o.distributed.world_size = c.ranks;
  o.distributed.rank = rank;
  o.distributed.rendezvous = "file://" + c.dir + "/rendezvous";
  o.distributed.timeout_s = 300;
  Clock::time_point first;
  double reduce_first = 0, seconds = 0, reduce = 0;
  size_t timed = 0;
  model::TrainCallbacks cb;
  cb.progress = [&](const model::TrainProgress& p) {
    if (p.steps == 1) {
      first = Clock::now();
      reduce_first = p.allreduce_s;
    } else {
      seconds = std::chrono::duration<double>(Clock::now() - first).count();
      reduce = p.allreduce_s - reduce_first;
      timed = p.steps - 1;
    }
  };
  model::Train(source, o, cb);
  if (rank == 0) {
    std::ofstream(c.dir + "/result.txt") << timed / seconds << " " << reduce / timed << "\n";
  }
}

/// The bare all-reduce of `floats` values: median seconds over `repeats`.
void AllReduceChild(const Config& c, int rank, int64_t floats, int repeats) {
  model::DistributedOptions d;
  d.world_size = c.ranks;
  d.rank = rank;
  d.rendezvous = "file://" + c.dir + "/rendezvous_ar";
  d.timeout_s = 300;
  model::ProcessGroup group(d);
  torch::Tensor flat = torch::ones({floats});
  group.AllReduceSum(flat, "warm-up");
  std::vector<double> s;
  for (int i = 0; i < repeats; ++i) {
    const Clock::time_point t = Clock::now();
    group.AllReduceSum(flat, "timing");
    s.push_back(std::chrono::duration<double>(Clock::now() - t).count());
  }
  std::sort(s.begin(), s.end());
  if (rank == 0) std::ofstream(c.dir + "/allreduce.txt") << s[s.size() / 2] << "\n";
}

/// Runs `child(rank)` in `ranks` forked processes; false if any failed.
template <typename F>
bool Fork(int ranks, F child) {
  std::vector<pid_t> pids;
  for (int r = 0; r < ranks; ++r) {
    const pid_t pid = fork();
    if (pid == 0) {
      int code = 0;
      try {
        child(r);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "distributed_bench rank %d: %s\n", r, e.what());
        code = 1;
      }
      std::fflush(nullptr);
      _exit(code);
    }
    pids.push_back(pid);
  }
  bool ok = true;
  for (pid_t pid : pids) {
    int status = 0;
    waitpid(pid, &status, 0);
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  return ok;
}

void Print(const std::string& name, double value, const std::string& unit,
           const std::string& conditions) {
  std::printf("{\"name\": \"%s\", \"value\": %.4g, \"unit\": \"%s\", \"conditions\": {%s}}\n",
              name.c_str(), value, unit.c_str(), conditions.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 8, threads = 2, ranks = 2, repeats = 20;
  std::string method = "vulcanvoxel";
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (has_value && !std::strcmp(argv[i], "--steps")) {
      steps = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--threads")) {
      threads = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--ranks")) {
      ranks = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--method")) {
      method = argv[++i];
    } else if (has_value && !std::strcmp(argv[i], "--allreduce-repeats")) {
      repeats = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "distributed_bench: unknown argument %s (flags: --steps N, --threads N, "
                   "--ranks N, --method M, --allreduce-repeats N)\n",
                   argv[i]);
      return 2;
    }
  }
  const model::MethodInfo* info = nullptr;
  for (const model::MethodInfo& m : model::Methods()) {
    if (method == m.cli) info = &m;
  }
  if (!info || steps < 1 || threads < ranks || ranks < 2 || repeats < 1) {
    std::fprintf(stderr,
                 "distributed_bench: need a --method of stowsim train, --steps >= 1, --ranks >= 2 "
                 "and --threads >= --ranks\n");
    return 2;
  }
  if (!model::DistributedAvailable()) {
    std::fprintf(stderr, "distributed_bench: this build has no Gloo (libgloo-dev)\n");
    return 2;
  }
  const std::string base =
      (fs::temp_directory_path() / ("distributed_bench_" + std::to_string(getpid()))).string();
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    double a = 0, b = 0;
    in >> a >> b;
    return std::make_pair(a, b);
  };
  const std::string what = "\"method\": \"" + method + "\", \"global_batch\": 32";
  std::vector<double> rates;
  for (const int world : {1, ranks}) {
    Config c;
    c.ranks = world;
    c.threads = threads / world;
    c.steps = steps;
    c.method = info->id;
    c.dir = base + "/train_" + std::to_string(world);
    fs::remove_all(c.dir);
    fs::create_directories(c.dir);
    if (!Fork(world, [&](int r) { TrainChild(c, r); })) {
      std::fprintf(stderr, "distributed_bench: the %d-process run failed\n", world);
      return 1;
    }
    const auto [rate, reduce] = read(c.dir + "/result.txt");
    rates.push_back(rate);
    const std::string cond = what + ", \"processes\": " + std::to_string(world) +
                             ", \"threads_per_process\": " + std::to_string(c.threads);
    Print("ddp_train_steps_per_s", rate, "steps/s", cond);
    Print("ddp_train_samples_per_s", rate * 32, "samples/s", cond);
    if (world > 1) {
      Print("ddp_allreduce_s_per_step", reduce, "s", cond);
      Print("ddp_allreduce_share_of_step", reduce * rate, "fraction", cond);
    }
  }
  Print("ddp_speedup", rates[1] / rates[0], "ratio",
        what + ", \"of\": \"" + std::to_string(ranks) + " processes x " +
            std::to_string(threads / ranks) + " threads over 1 x " + std::to_string(threads) +
            "\"");
  // The bare all-reduce of one step's gradients.
  int64_t floats = 0;
  for (const torch::Tensor& p : model::MakeMethodModel(info->id, 0)->weights().parameters()) {
    floats += p.numel();
  }
  Config c;
  c.ranks = ranks;
  c.dir = base + "/allreduce";
  fs::create_directories(c.dir);
  if (!Fork(ranks, [&](int r) { AllReduceChild(c, r, floats, repeats); })) return 1;
  const double s = read(c.dir + "/allreduce.txt").first;
  const std::string cond = what + ", \"processes\": " + std::to_string(ranks) +
                           ", \"bytes\": " + std::to_string(floats * 4) +
                           ", \"transport\": \"gloo tcp, loopback\"";
  Print("ddp_bare_allreduce_s", s, "s", cond);
  Print("ddp_bare_allreduce_algbw", floats * 4 / s / 1e9, "GB/s", cond);
  fs::remove_all(base);
  return 0;
}
