// `stowsim demo`: the whole system on a small built-in default, one command:
// generate train and test sets, train VulcanVoxel (and, with --methods, the
// flow-matching baselines) on the CPU, predict on the held-out set, evaluate with the paper's
// protocol (static cost against the reconstructed and true meshes, physics replay of the top 5),
// write the report and print the main table. Each step is a stowsim command run in this process
// (RunStowsim), so it behaves exactly like running them by hand; a rerun resumes (complete shards
// and the last checkpoint are kept).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "core/errors.h"
#include "core/share_dir.h"
#include "model/method.h"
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
  std::string methods = "vulcanvoxel";
  int baseline_epochs = 10;
};

/// The methods of a --methods value: "all", or a comma-separated list of
/// --method values (model/method.h), in the tables' order, without repeats.
std::vector<const model::MethodInfo*> ParseMethods(const std::string& list) {
  std::vector<bool> wanted(model::Methods().size(), list == "all");
  if (list != "all") {
    size_t begin = 0;
    while (begin <= list.size()) {
      const size_t end = std::min(list.find(',', begin), list.size());
      const std::string name = list.substr(begin, end - begin);
      const model::MethodInfo* m = nullptr;
      for (size_t i = 0; i < model::Methods().size(); ++i) {
        if (name == model::Methods()[i].cli) {
          m = &model::Methods()[i];
          wanted[i] = true;
        }
      }
      if (!m) {
        ThrowInputError("command line", "--methods", list,
                        "must be all or a comma-separated list of " + model::MethodChoices());
      }
      begin = end + 1;
    }
  }
  // A student needs its teacher: VulcanVoxel (first in the tables' order).
  for (size_t i = 0; i < wanted.size(); ++i) {
    if (wanted[i] && model::Methods()[i].teacher) wanted[0] = true;
  }
  std::vector<const model::MethodInfo*> out;
  for (size_t i = 0; i < wanted.size(); ++i) {
    if (wanted[i]) out.push_back(&model::Methods()[i]);
  }
  return out;
}

int RunDemo(const DemoOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string t = std::to_string(threads);
  const std::string train = o.out + "/data/train", test = o.out + "/data/test";
  const std::string report = o.out + "/report";
  const std::vector<const model::MethodInfo*> methods = ParseMethods(o.methods);
  struct Step {
    std::string what;
    std::vector<std::string> args;
  };
  std::vector<Step> steps = {
      {"generating the training set",
       {"generate", "--config", o.config, "--episodes", std::to_string(o.train_episodes), "--out",
        train, "--seed", std::to_string(o.seed), "--threads", t}},
      {"generating the held-out test set",
       {"generate", "--config", o.config, "--episodes", std::to_string(o.test_episodes), "--out",
        test, "--seed", std::to_string(o.seed + 1000003), "--threads", t}},
  };
  std::vector<std::string> evaluate = {"evaluate", "--data", test};
  std::string first_run;
  for (const model::MethodInfo* m : methods) {
    const bool vv = m->id == model::MethodId::kVulcanVoxel;
    const std::string run = o.out + "/runs/" + m->cli;
    const std::string preds = o.out + (vv ? std::string("/predictions.h5")
                                          : "/predictions_" + std::string(m->cli) + ".h5");
    if (first_run.empty()) first_run = run;
    if (m->teacher) {
      steps.push_back({"distilling " + std::string(m->name) + " from VulcanVoxel on the CPU",
                       {"distill", "--teacher", o.out + "/runs/vulcanvoxel", "--data", train,
                        "--out", run, "--epochs", std::to_string(o.baseline_epochs), "--lr",
                        std::to_string(o.lr), "--threads", t, "--seed", std::to_string(o.seed)}});
    } else {
      steps.push_back({"training " + std::string(m->name) + " on the CPU",
                       {"train", "--method", m->cli, "--data", train, "--out", run, "--epochs",
                        std::to_string(vv ? o.epochs : o.baseline_epochs), "--lr",
                        std::to_string(o.lr), "--threads", t, "--seed", std::to_string(o.seed)}});
    }
    steps.push_back({"predicting blade poses on the test set with " + std::string(m->name),
                     {"predict", "--model", run, "--data", test, "--k", "5", "--candidates", "100",
                      "--out", preds, "--threads", t}});
    evaluate.insert(evaluate.end(), {"--pred", preds});
  }
  evaluate.insert(evaluate.end(), {"--out", report, "--threads", t});
  steps.push_back({"evaluating (static cost, physics replay) and writing the report", evaluate});
  for (size_t i = 0; i < steps.size(); ++i) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("\n== [%zu/%zu] %s (%.0f s so far)\n   stowsim", i + 1, steps.size(),
                steps[i].what.c_str(), elapsed);
    for (const std::string& a : steps[i].args) std::printf(" %s", a.c_str());
    std::printf("\n");
    std::fflush(stdout);
    const int rc = RunStowsim(steps[i].args);
    if (rc != 0) {
      std::fprintf(stderr, "demo: step %zu (%s) failed with exit code %d\n", i + 1,
                   steps[i].what.c_str(), rc);
      return rc;
    }
  }
  const double total = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf(
      "\nDemo finished in %.1f min. Report: %s/index.html (also tables.md, metrics.json, "
      "CSVs); training log: %s/log.csv and log.png.\n",
      total / 60.0, report.c_str(), first_run.c_str());
  return 0;
}

}  // namespace

Command AddDemoCommand(CLI::App& root) {
  auto o = std::make_shared<DemoOptions>();
  o->config = StowsimRoot() + "/scenes/default.yaml";
  CLI::App* cmd = root.add_subcommand(
      "demo",
      "The whole system on a small built-in default, with progress throughout: generate a\n"
      "training and a held-out test set (default family), train VulcanVoxel on the CPU (and with\n"
      "--methods the paper's flow-matching baselines), predict the top-5 blade poses and 100\n"
      "candidates per test scene with each, evaluate them with the paper's\n"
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
  cmd->add_option("--methods", o->methods,
                  "the methods to train and compare: all, or a comma-separated list of " +
                      model::MethodChoices() +
                      " (each more adds a few minutes; all: about 30 min on 2 cores; vv-distill "
                      "brings vulcanvoxel, its teacher)")
      ->capture_default_str();
  cmd->add_option("--baseline-epochs", o->baseline_epochs,
                  "training epochs of each flow-matching baseline and of the student")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  return {cmd, [o] { return RunDemo(*o); }};
}

}  // namespace stowsim::apps
