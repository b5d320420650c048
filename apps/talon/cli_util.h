/// @file
/// Small helpers shared by the `talon` subcommands: argument parsing, the planner-file options,
/// progress lines, plotters and JSON output.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "talon/core/parse.h"
#include "talon/core/progress.h"
#include "talon/core/types.h"
#include "talon/planner/pipeline.h"

namespace talon::cli {

/// Parses a 6-number condition.
scene::Condition parseCondition(const std::string& text, const std::string& what);

/// Splits "a,b,c" into its non-empty items.
std::vector<std::string> splitList(const std::string& text);

/// A JSON array from an Eigen vector.
nlohmann::ordered_json toJson(const VecX& v);

/// Prints @p value as one line of JSON on stdout.
void printJson(const nlohmann::ordered_json& value);

/// @p arg quoted for a POSIX shell when it holds anything but [A-Za-z0-9-_./,=:+@%].
std::string shellQuoted(const std::string& arg);
/// Records the program's command line (main() calls it first).
void setInvocation(int argc, char** argv);
/// The command line as given, "talon ..." with shell quoting where needed: what the results
/// record as their command, every option included.
const std::string& invocation();
/// Whether the program runs with --quiet.
bool quietInvocation();

/// Checks that an output @p out ends in ".json" (its .md and .png siblings are named from its
/// stem) and is none of @p inputs; returns the stem.
std::string jsonOutputStem(const std::string& out, const std::vector<std::string>& inputs = {});
/// Writes an evaluation's results: @p j to @p out (a .json, see jsonOutputStem), @p md beside it
/// (.md) and on stdout, and the figure of tools/@p plotter beside it (.png).
void writeEvaluation(const std::string& out, const nlohmann::ordered_json& j, const std::string& md,
                     const std::string& plotter);
/// Throws InputError if @p out names the same file as one of @p inputs.
void refuseOverwritingInputs(const std::string& out, const std::vector<std::string>& inputs);

/// Adds --robot, --scene, --optimizer and --heuristic options to @p app.
void addPlannerOptions(CLI::App* app, planner::PlannerFiles* files);

/// Writes @p text to @p path, creating its directory if needed.
void writeOutput(const std::string& path, const std::string& text);

/// Runs /usr/bin/python3 tools/@p script with @p args as its argv (no shell: any file name is
/// passed as it is); throws InputError if it fails.
void runPlotter(const std::string& script, const std::vector<std::string>& args);

/// Thrown when a command did its work but the result did not pass (a plan that is not usable):
/// the program prints it and exits with 1 (README: exit codes).
class NotPassed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Checks, before any work, that each non-empty path in @p paths can be written (see
/// talon::checkWritable); @p create_directories creates their folders first.
void checkOutputs(const std::vector<std::string>& paths, bool create_directories = false);

}  // namespace talon::cli
