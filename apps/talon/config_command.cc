#include <functional>
#include <iostream>
#include <map>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/critic/settings.h"
#include "talon/deploy/settings.h"
#include "talon/init/heuristic.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"
#include "talon/train/evolution.h"

namespace talon::cli {

namespace {

// Every settings file: its table (of a file) and its default path.
struct SettingsKind {
  std::function<std::string(const std::string&)> table;
  std::function<std::string()> path;
};

template <class S>
SettingsKind kind(std::string (*path)()) {
  return {[](const std::string& file) {
            return "# " + file + "\n" + fieldTable(S::schema().rows(S::schema().load(file)));
          },
          path};
}

const std::map<std::string, SettingsKind>& kinds() {
  static const std::map<std::string, SettingsKind> k = {
      {"robot", kind<robot::RobotParams>(robot::defaultRobotPath)},
      {"optimizer", kind<opt::OptimizerSettings>(opt::defaultOptimizerPath)},
      {"heuristic", kind<init::HeuristicSettings>(init::defaultHeuristicPath)},
      {"sim", kind<sim::SimSettings>(sim::defaultSimPath)},
      {"evolution", kind<learn::EvolutionSettings>(learn::defaultEvolutionPath)},
      {"critic", kind<critic::CriticSettings>(critic::defaultCriticPath)},
      {"deploy", kind<deploy::DeploySettings>(deploy::defaultDeployPath)}};
  return k;
}

}  // namespace

void registerConfigCommands(CLI::App& app) {
  auto which = std::make_shared<std::string>();
  auto file = std::make_shared<std::string>();
  CLI::App* config = app.add_subcommand("config", "Settings files");
  config->require_subcommand(1);
  CLI::App* show = config->add_subcommand(
      "show", "Every field of a settings file with its value, unit, range and meaning");
  show->add_option("which", *which, "robot, optimizer, heuristic, sim, evolution, critic or deploy")
      ->required();
  show->add_option("--file", *file, "The file (default: the shipped one)");
  show->callback([which, file] {
    const auto it = kinds().find(*which);
    if (it == kinds().end())
      throw InputError("config show: unknown settings '" + *which +
                       "' (robot, optimizer, heuristic, sim, evolution, critic, deploy)");
    std::cout << it->second.table(file->empty() ? it->second.path() : *file);
  });
}

}  // namespace talon::cli
