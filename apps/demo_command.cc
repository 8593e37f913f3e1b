// `stowsim demo`: the whole system on a small built-in default, one command:
// generate train and test sets, train VulcanVoxel on the CPU, predict on the
// held-out set, evaluate with the paper's protocol (static cost against the
// reconstructed and true meshes, physics replay of the top 5), write the
// report and print the main table. Each step is a stowsim command run in this
// process (RunStowsim), so it behaves exactly like running them by hand; a
// rerun resumes (complete shards and the last checkpoint are kept).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "core/errors.h"
#include "sim/scene_config.h"

namespace stowsim::apps {
namespace {

struct DemoOptions {
  std::string out = "out/demo";
  std::string config;
  int train_episodes = 240;
  int test_episodes = 40;
  int epochs = 20;
  double lr = 1e-3;
  int threads = 0;
  uint64_t seed = 1;
};

int RunDemo(const DemoOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string t = std::to_string(threads);
  const std::string train = o.out + "/data/train", test = o.out + "/data/test";
  const std::string run = o.out + "/runs/vulcanvoxel", preds = o.out + "/predictions.h5";
  const std::string report = o.out + "/report";
  struct Step {
    const char* what;
    std::vector<std::string> args;
  };
  const std::vector<Step> steps = {
      {"generating the training set",
       {"generate", "--config", o.config, "--episodes", std::to_string(o.train_episodes), "--out",
        train, "--seed", std::to_string(o.seed), "--threads", t}},
      {"generating the held-out test set",
       {"generate", "--config", o.config, "--episodes", std::to_string(o.test_episodes), "--out",
        test, "--seed", std::to_string(o.seed + 1000003), "--threads", t}},
      {"training VulcanVoxel on the CPU",
       {"train", "--data", train, "--out", run, "--epochs", std::to_string(o.epochs), "--lr",
        std::to_string(o.lr), "--threads", t, "--seed", std::to_string(o.seed)}},
      {"predicting blade poses on the test set",
       {"predict", "--model", run, "--data", test, "--k", "5", "--candidates", "100", "--out",
        preds, "--threads", t}},
      {"evaluating (static cost, physics replay) and writing the report",
       {"evaluate", "--data", test, "--pred", preds, "--out", report, "--threads", t}},
  };
  for (size_t i = 0; i < steps.size(); ++i) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("\n== [%zu/%zu] %s (%.0f s so far)\n   stowsim", i + 1, steps.size(), steps[i].what,
                elapsed);
    for (const std::string& a : steps[i].args) std::printf(" %s", a.c_str());
    std::printf("\n");
    std::fflush(stdout);
    const int rc = RunStowsim(steps[i].args);
    if (rc != 0) {
      std::fprintf(stderr, "demo: step %zu (%s) failed with exit code %d\n", i + 1, steps[i].what,
                   rc);
      return rc;
    }
  }
  const double total = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf(
      "\nDemo finished in %.1f min. Report: %s/index.html (also tables.md, metrics.json, "
      "CSVs); training log: %s/log.csv and log.png.\n",
      total / 60.0, report.c_str(), run.c_str());
  return 0;
}

}  // namespace

Command AddDemoCommand(CLI::App& root) {
  auto o = std::make_shared<DemoOptions>();
  o->config = sim::StowsimRoot() + "/scenes/default.yaml";
  CLI::App* cmd = root.add_subcommand(
      "demo",
      "The whole system on a small built-in default, with progress throughout: generate a\n"
      "training and a held-out test set (default family), train VulcanVoxel on the CPU, predict\n"
      "the top-5 blade poses and 100 candidates per test scene, evaluate them with the paper's\n"
      "protocol and physics replay against the Production and Oracle rows, write OUT/report/\n"
      "and print the main table. About 10-15 minutes on 2 cores with the defaults. A rerun\n"
      "resumes: complete shards and the last training checkpoint are kept.");
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--config", o->config, "scene family YAML for both sets")->capture_default_str();
  cmd->add_option("--train-episodes", o->train_episodes, "training episodes")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->add_option("--test-episodes", o->test_episodes, "held-out test episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--epochs", o->epochs, "training epochs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--lr", o->lr,
                  "Adam learning rate (the paper's 1e-4 needs far more steps than a few CPU "
                  "minutes give)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads for every step (0 = all cores)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "base seed of the training set (the test set uses another)")
      ->capture_default_str();
  return {cmd, [o] { return RunDemo(*o); }};
}

}  // namespace stowsim::apps
