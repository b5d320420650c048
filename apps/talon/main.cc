/// @file
/// The `talon` command-line program.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <exception>
#include <iostream>

#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/progress.h"

int main(int argc, char** argv) {
  CLI::App app{"Talon: whole-body aerial grasping planner, learned priors and critic"};
  app.set_version_flag("--version", std::string("talon ") + TALON_VERSION);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every default
  app.add_flag_function(
      "--quiet", [](std::int64_t) { talon::Progress::setQuiet(true); },
      "No progress lines on stderr");
  talon::cli::registerRobotCommands(app);
  talon::cli::registerPlanCommands(app);
  talon::cli::registerBenchCommands(app);
  talon::cli::registerCalibrateCommands(app);
  talon::cli::registerExperimentCommands(app);
  talon::cli::registerSimulateCommands(app);
  talon::cli::registerLearnCommands(app);
  talon::cli::registerConfigCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; real parse errors get one line.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "talon: error: " << e.what() << " (see --help)" << std::endl;
    return e.get_exit_code();
  } catch (const talon::InputError& e) {
    std::cerr << "talon: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "talon: internal error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
