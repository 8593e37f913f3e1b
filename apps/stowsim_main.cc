// stowsim: the command-line program. Each subcommand lives in its own file
// (apps/*_command.cc); errors from bad input end as one line on stderr and
// exit code 2, other failures exit 1.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "core/errors.h"
#include "core/version.h"

namespace stowsim::apps {

int RunStowsim(const std::vector<std::string>& args) {
  CLI::App app{
      "stowsim: synthetic blade-insertion episodes for robotic stowing into fabric pods.\n"
      "Run `stowsim <command> --help` for each command's options.",
      "stowsim"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("stowsim ") + kVersion);
  const std::vector<Command> commands = {
      AddSceneCommand(app),         AddGenerateCommand(app),    AddInspectCommand(app),
      AddExportEpisodeCommand(app), AddExportCocoCommand(app),  AddCostCommand(app),
      AddVoxelizeCommand(app),      AddReplayCommand(app),      AddEvaluateCommand(app),
      AddCalibrateCommand(app),     AddTrainCommand(app),       AddDistillCommand(app),
      AddPredictCommand(app),       AddExportModelCommand(app), AddDemoCommand(app),
  };
  // CLI11 parses a reversed vector of the arguments after the program name.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const auto& command : commands) {
      if (*command.app) return command.run();
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace stowsim::apps

int main(int argc, char** argv) {
  return stowsim::apps::RunStowsim(std::vector<std::string>(argv + 1, argv + argc));
}
