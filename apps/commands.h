#pragma once
// The stowsim subcommands. Each Add*Command registers its options on `root`
// and returns the subcommand with the function that runs it.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace stowsim::apps {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddSceneCommand(CLI::App& root);
Command AddGenerateCommand(CLI::App& root);
Command AddInspectCommand(CLI::App& root);
Command AddExportEpisodeCommand(CLI::App& root);
Command AddExportCocoCommand(CLI::App& root);
Command AddCostCommand(CLI::App& root);
Command AddVoxelizeCommand(CLI::App& root);
Command AddReplayCommand(CLI::App& root);
Command AddEvaluateCommand(CLI::App& root);
Command AddCalibrateCommand(CLI::App& root);
Command AddTrainCommand(CLI::App& root);
Command AddDistillCommand(CLI::App& root);
Command AddPredictCommand(CLI::App& root);
Command AddExportModelCommand(CLI::App& root);
Command AddDemoCommand(CLI::App& root);

/// Runs one stowsim command line (the arguments after the program name) in
/// this process, exactly as `stowsim ARGS...` would: its exit code, 2 for bad
/// input (after one line on stderr), 1 for other failures.
int RunStowsim(const std::vector<std::string>& args);

}  // namespace stowsim::apps
