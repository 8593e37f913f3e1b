// stowsim: the command-line program. Each subcommand lives in its own file
// (apps/*_command.cc); errors from bad input end as one line on stderr and
// exit code 2, other failures exit 1.
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "core/errors.h"

int main(int argc, char** argv) {
  CLI::App app{
      "stowsim: synthetic blade-insertion episodes for robotic stowing into fabric pods.\n"
      "Run `stowsim <command> --help` for each command's options."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stowsim 0.1.0");
  const std::vector<stowsim::apps::Command> commands = {
      stowsim::apps::AddSceneCommand(app),   stowsim::apps::AddGenerateCommand(app),
      stowsim::apps::AddInspectCommand(app), stowsim::apps::AddExportEpisodeCommand(app),
      stowsim::apps::AddCostCommand(app),          stowsim::apps::AddVoxelizeCommand(app),
      stowsim::apps::AddReplayCommand(app),
      stowsim::apps::AddEvaluateCommand(app),
      stowsim::apps::AddTrainCommand(app),   stowsim::apps::AddPredictCommand(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const auto& command : commands) {
      if (*command.app) return command.run();
    }
  } catch (const stowsim::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
