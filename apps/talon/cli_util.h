/// @file
/// What the `talon` subcommands share: the session's file options, argument parsing, progress
/// bars, the output checks and writers, and the plotters.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "talon/core/enum_names.h"
#include "talon/core/file_io.h"
#include "talon/core/parse.h"
#include "talon/core/progress.h"
#include "talon/core/types.h"
#include "talon/deploy/session.h"
#include "talon/experiments/evaluation.h"
#include "talon/view/plot.h"

namespace talon::cli {

/// Which session files a command takes on its command line.
enum SessionOptions : unsigned {
  kPlannerFiles = 1,  ///< --robot, --scene, --optimizer, --heuristic
  kPriorFile = 2,     ///< --prior (alias --online)
  kCriticFiles = 4,   ///< --critic, --critic-config
  kDeployFile = 8,    ///< --deploy-config
  kSimFile = 16,      ///< --sim
  kAllFiles = 31,
};
/// Adds the options of @p which to @p app, filling @p files. With the planner's files comes
/// --task NAME, which sets every file to the task's defaults (deploy::SessionFiles::forTask;
/// @p offline_prior, when given, to the task's Offline prior) before the file options given
/// beside it apply.
void addSessionOptions(CLI::App* app, deploy::SessionFiles* files, unsigned which = kAllFiles,
                       std::string* offline_prior = nullptr);

/// The common options of a sampled-condition study (--conditions, --seed, --jobs) with their
/// defaults in @p request.
void addRequestOptions(CLI::App* app, experiments::EvalRequest* request, int* jobs,
                       const std::string& seed_doc = "Condition seed");
/// @p request with its thread count (from --jobs) and progress bars named after @p label.
experiments::EvalRequest withRun(experiments::EvalRequest request, int jobs,
                                 const std::string& label);
/// Progress bars on stderr, one per stage, named "@p label STAGE".
experiments::StudyProgress progressBars(const std::string& label);

/// A CLI11 check from @p parse, which throws InputError on bad text (its message is the error).
CLI::Validator inputCheck(std::function<void(const std::string&)> parse, const std::string& name);

/// Adds option @p name that sets @p value to the enum value it names (EnumNames); an unknown
/// name is refused with the list of choices. @p value is an enum, or a std::optional of one
/// (absent: unset).
template <class T>
CLI::Option* addChoice(CLI::App* app, const std::string& name, T* value, const std::string& doc) {
  using E = EnumOf<T>;
  const auto& names = EnumNames<E>::names;
  CLI::Option* o = app->add_option_function<std::string>(
      name, [value, name](const std::string& text) { *value = parseEnum<E>(text, name); },
      doc + ": " + detail::choiceList(names, std::size(names)));
  if constexpr (std::is_same_v<T, E>) o->default_str(enumName(*value));
  return o;
}

/// Parses a 6-number condition.
scene::Condition parseCondition(const std::string& text, const std::string& what);

/// Records the program's command line (main() calls it first).
void setInvocation(int argc, char** argv);
/// The command line as given, "talon ..." with shell quoting where needed: what the results
/// record as their command, every option included.
const std::string& invocation();
/// Whether the program runs with --quiet.
bool quietInvocation();

/// Thrown when a command did its work but the result did not pass (a plan that is not usable):
/// the program prints it and exits with 1 (README: exit codes).
class NotPassed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An evaluation's outputs: @p json and, beside it, the same name with .md (the table) and .png
/// (the figure) in place of a ".json" ending.
struct EvalOutputs {
  std::string json, md, png;
  static EvalOutputs of(const std::string& json);
};

/// Checks, before any work, that each non-empty path in @p paths can be written (see
/// talon::checkWritable); @p create_directories creates their folders first.
void checkOutputs(const std::vector<std::string>& paths, bool create_directories = false);

}  // namespace talon::cli
