/// @file
/// The `talon` command-line program.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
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
// folder would put files at the filesystem root), a thread count is 0 (all cores) .. 1024, a
// count of conditions 1 .. 200,000.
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
    // A count of conditions sizes the work and the memory of every command that takes one
    // (2e9 allocated 100 GB or ran unbounded): 1 .. 200,000 (hours of planning) for all.
    if (name == "--conditions") option->check(CLI::Range(1, 200000));
  }
  for (CLI::App* sub : app->get_subcommands({}))
    checkCommonOptions(sub);
}

// The options that name what a command writes. Every other option and positional that names an
// existing file is an input; --checkpoint, --parts and --update-doc are state a command resumes
// or updates in place, neither.
bool isOutputOption(const std::string& name) {
  return name == "--out" || name == "--log" || name == "--plot" || name == "--report" ||
         name == "--frames" || name == "--json";
}
bool isStateOption(const std::string& name) {
  return name == "--checkpoint" || name == "--parts" || name == "--update-doc";
}

// One place for every command's files (issue 22): an output is never an input of the same call
// nor another output (talon::refuseOverlappingFiles), and an output value that starts with '-'
// is a forgotten value ("--out --plot"), not a file name.
void checkCallFiles(const CLI::App& root) {
  std::vector<talon::NamedPath> outputs, inputs, folders;
  for (const CLI::App* app = &root; app != nullptr;) {
    for (const CLI::Option* option : app->get_options({})) {
      const std::string name = option->get_name();
      // Not given: its default (a shipped model or settings file the command reads, or the
      // default output) counts too.
      std::vector<std::string> values = option->results();
      if (values.empty() && !option->get_default_str().empty())
        values.push_back(option->get_default_str());
      for (const std::string& value : values) {
        if (isOutputOption(name)) {
          if (!value.empty() && value.front() == '-')
            throw talon::InputError(name + " " + value +
                                    ": looks like an option, not a file name (a value is missing)");
          // matplotlib adds ".png" to a name without it: the file written would not be the
          // one checked here.
          if (name == "--plot" && !value.empty() &&
              std::filesystem::path(value).extension() != ".png")
            throw talon::InputError("--plot " + value + ": give a .png file name");
          if (name == "--frames")
            folders.push_back({name, value});  // a folder of frame files, checked below
          else
            outputs.push_back({name, value});
        } else if (!isStateOption(name)) {
          std::error_code ec;
          if (!value.empty() && std::filesystem::is_regular_file(value, ec))
            inputs.push_back({name, value});
        }
      }
    }
    const std::vector<const CLI::App*> chosen = app->get_subcommands({});
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : chosen)
      if (sub->parsed()) next = sub;
    app = next;
  }
  talon::refuseOverlappingFiles(outputs, inputs);
  // A frames folder gets files of its own naming (frame_+NNNNN.ppm): it may hold no input.
  for (const talon::NamedPath& folder : folders) {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::weakly_canonical(folder.path, ec);
    for (const talon::NamedPath& input : inputs) {
      const std::filesystem::path in = std::filesystem::weakly_canonical(input.path, ec);
      if (!ec && in.parent_path() == dir)
        throw talon::InputError(folder.name + " " + folder.path + ": holds the input " +
                                input.name + " " + input.path +
                                " (its frame files would replace it); give another folder");
    }
  }
}

// Edit distance of two command names (insertions, deletions, substitutions, transpositions).
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i)
    d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j)
    d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// A mistyped command ("talon plna", "talon experiment landscap") is named with the nearest
// commands of its level, before CLI11 would only say that a subcommand is required. Walks the
// words before the first option down the command tree.
void refuseUnknownCommand(const CLI::App& root, int argc, char** argv) {
  const CLI::App* app = &root;
  std::string path = "talon";
  auto commandsOf = [](const CLI::App* a) {
    std::vector<std::string> names;
    for (const CLI::App* sub : a->get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    return names;
  };
  int i = 1;
  for (; i < argc; ++i) {
    const std::string word = argv[i];
    const std::vector<const CLI::App*> subs =
        app->get_subcommands([](const CLI::App*) { return true; });
    if (word.empty() || word.front() == '-' || subs.empty()) return;
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : subs)
      if (sub->check_name(word)) next = sub;
    if (next != nullptr) {
      app = next;
      path += " " + word;
      continue;
    }
    std::size_t best = std::string::npos;
    std::vector<std::string> near;
    const std::vector<std::string> all = commandsOf(app);
    for (const std::string& name : all) {
      const std::size_t dist = editDistance(word, name);
      if (dist < best) best = dist, near.clear();
      if (dist == best) near.push_back(name);
    }
    std::string message = "'" + word + "' is not a command of " + path;
    if (best <= std::max<std::size_t>(2, word.size() / 3))
      message += "; did you mean " + fmt::format("'{}'", fmt::join(near, "' or '")) + "?";
    else
      message += fmt::format(" (its commands: {})", fmt::join(all, ", "));
    throw talon::InputError(message);
  }
  // The words ran out at a level that needs one more ("talon sim"): name its commands.
  if (i == argc && app->get_require_subcommand_min() > 0)
    throw talon::InputError(fmt::format("{} needs a command: {} (see {} --help)", path,
                                        fmt::join(commandsOf(app), ", "), path));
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
  talon::cli::registerMissionCommands(app);
  talon::cli::registerMovingCommands(app);
  makeNumbersStrict(&app);
  checkCommonOptions(&app);
  // Runs after every option is parsed and validated, before any command's callback.
  app.parse_complete_callback([&app] { checkCallFiles(app); });
  try {
    refuseUnknownCommand(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; real parse errors get one line.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "talon: error: " << e.what() << " (see --help)" << std::endl;
    return 2;  // bad input, like every other input error (README: exit codes)
  } catch (const talon::InputError& e) {
    talon::removeEmptyCreatedFolders();
    std::cerr << "talon: error: " << e.what() << std::endl;
    return 2;
  } catch (const talon::cli::NotPassed& e) {
    std::cerr << "talon: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    talon::removeEmptyCreatedFolders();
    std::cerr << "talon: internal error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
