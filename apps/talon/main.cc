/// @file
/// The `talon` command-line program.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <exception>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/core/progress.h"

namespace {

// Every numeric option of every command is read strictly (one place for all of them): plain
// decimal, finite, no "0x10", "3x", "nan" or "-1" for a seed. CLI11's own conversion would
// accept some of these (strtoull wraps "-1" to 2^64 - 1).
CLI::Validator strictNumber(const std::string& type) {
  return talon::cli::inputCheck(
      [type](const std::string& text) {
        if (type == "UINT")
          talon::parseUnsigned(text, "value");
        else if (type == "INT")
          talon::parseInteger(text, "value", INT32_MIN, INT32_MAX);
        else
          talon::parseReal(text, "value");
      },
      "strict " + type);
}

void makeNumbersStrict(CLI::App* app) {
  for (CLI::Option* option : app->get_options({})) {
    const std::string type = option->get_type_name();
    if (type == "UINT" || type == "INT" || type == "FLOAT") option->check(strictNumber(type));
  }
  for (CLI::App* sub : app->get_subcommands({}))
    makeNumbersStrict(sub);
}

// Options every command shares, checked in one place: an output path is never empty (an empty
// folder would put files at the filesystem root), a thread count is 0 (all cores) .. 1024.
void checkCommonOptions(CLI::App* app) {
  for (CLI::Option* option : app->get_options({})) {
    const std::string name = option->get_name();
    if (name == "--out" || name == "--update-doc" || name == "--only" || name == "--counts" ||
        name == "--checkpoint" || name == "--parts")
      option->check(talon::cli::inputCheck(
          [](const std::string& text) {
            if (text.empty()) throw talon::InputError("empty value");
          },
          "non-empty"));
    if (name == "--jobs") option->check(CLI::Range(0, 1024));
  }
  for (CLI::App* sub : app->get_subcommands({}))
    checkCommonOptions(sub);
}

}  // namespace

int main(int argc, char** argv) {
  talon::cli::setInvocation(argc, argv);
  CLI::App app{"Talon: whole-body aerial grasping planner, learned priors and critic"};
  app.set_version_flag("--version", std::string("talon ") + TALON_VERSION);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every default
  app.add_flag_function(
      "--quiet", [](std::int64_t) { talon::Progress::setQuiet(true); },
      "No progress lines on stderr");
  talon::cli::registerPlanCommands(app);
  talon::cli::registerLearnCommands(app);
  talon::cli::registerStudyCommands(app);
  talon::cli::registerSettingsCommands(app);
  makeNumbersStrict(&app);
  checkCommonOptions(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; real parse errors get one line.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "talon: error: " << e.what() << " (see --help)" << std::endl;
    return 2;  // bad input, like every other input error (README: exit codes)
  } catch (const talon::InputError& e) {
    std::cerr << "talon: error: " << e.what() << std::endl;
    return 2;
  } catch (const talon::cli::NotPassed& e) {
    std::cerr << "talon: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "talon: internal error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
