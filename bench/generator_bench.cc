// End-to-end episode generation throughput: episodes per second for a family
// (scene, render, policy, affordance set, perception, replay, hash, HDF5 shard),
// with 1 and with N threads in the same run, and the per-stage split: thread
// CPU milliseconds per episode of each stage (generator::EpisodeTimings) and
// the wall milliseconds per episode of writing shards. One JSON object per
// result (DESIGN.md §8).
//   build/bench/generator_bench [--family scenes/default.yaml] [--episodes 16] [--threads 2]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>

#include "generator/generate.h"

int main(int argc, char** argv) {
  std::string family = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";
  int episodes = 16, threads = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--family")) family = argv[i + 1];
    if (!std::strcmp(argv[i], "--episodes")) episodes = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
  }
  for (const int t : {1, threads}) {
    const std::string dir = "/tmp/stowsim_generator_bench_" + std::to_string(t);
    std::filesystem::remove_all(dir);
    stowsim::generator::GenerateOptions o;
    o.config_path = family;
    o.episodes = episodes;
    o.out_dir = dir;
    o.threads = t;
    o.progress = false;
    const auto start = std::chrono::steady_clock::now();
    const auto summary = stowsim::generator::RunGenerate(o);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "{\"name\": \"episodes_per_second\", \"value\": %.3f, \"unit\": \"episodes/s\", "
        "\"conditions\": "
        "{\"family\": \"%s\", \"threads\": %d, \"episodes\": %d, \"hardware_threads\": %u}}\n",
        summary.episodes / s, family.c_str(), t, episodes, std::thread::hardware_concurrency());
    const stowsim::generator::EpisodeTimings& c = summary.stage_cpu;
    const int n = std::max(1, summary.generated);
    for (const auto& [stage, seconds] : {std::pair<const char*, double>{"scene", c.scene},
                                         {"render", c.render},
                                         {"cost_field", c.cost_field},
                                         {"policy", c.policy},
                                         {"affordances", c.affordances},
                                         {"perception", c.perception},
                                         {"replay", c.replay},
                                         {"hash", c.hash},
                                         {"all_stages", c.total()}}) {
      std::printf(
          "{\"name\": \"generator_stage_ms_%s\", \"value\": %.2f, \"unit\": \"ms/episode "
          "(thread CPU)\", \"conditions\": {\"family\": \"%s\", \"threads\": %d, "
          "\"episodes\": %d, \"share\": %.3f}}\n",
          stage, 1e3 * seconds / n, family.c_str(), t, n, c.total() > 0 ? seconds / c.total() : 0);
    }
    std::printf(
        "{\"name\": \"generator_stage_ms_shard_write\", \"value\": %.2f, \"unit\": "
        "\"ms/episode (wall)\", \"conditions\": {\"family\": \"%s\", \"threads\": %d, "
        "\"episodes\": %d}}\n",
        1e3 * summary.write_seconds / n, family.c_str(), t, n);
    std::filesystem::remove_all(dir);
  }
  return 0;
}
