#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/critic/settings.h"
#include "talon/init/heuristic.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"
#include "talon/train/evolution.h"

namespace talon::cli {

namespace {

struct ConfigOptions {
  std::string which;
  std::string file;
};

template <class S>
void show(const Schema<S>& schema, const std::string& path) {
  std::cout << "# " << path << "\n" << fieldTable(schema.rows(schema.load(path)));
}

void runShow(const ConfigOptions& o) {
  auto path = [&](const std::string& fallback) { return o.file.empty() ? fallback : o.file; };
  if (o.which == "robot")
    show(robot::RobotParams::schema(), path(robot::defaultRobotPath()));
  else if (o.which == "optimizer")
    show(opt::OptimizerSettings::schema(), path(opt::defaultOptimizerPath()));
  else if (o.which == "heuristic")
    show(init::HeuristicSettings::schema(), path(init::defaultHeuristicPath()));
  else if (o.which == "sim")
    show(sim::SimSettings::schema(), path(sim::defaultSimPath()));
  else if (o.which == "evolution")
    show(learn::EvolutionSettings::schema(), path(learn::defaultEvolutionPath()));
  else if (o.which == "critic")
    show(critic::CriticSettings::schema(), path(critic::defaultCriticPath()));
  else
    throw InputError("config show: unknown settings '" + o.which +
                     "' (robot, optimizer, heuristic, sim, evolution, critic)");
}

}  // namespace

void registerConfigCommands(CLI::App& app) {
  auto o = std::make_shared<ConfigOptions>();
  CLI::App* config = app.add_subcommand("config", "Settings files");
  config->require_subcommand(1);
  CLI::App* show_cmd = config->add_subcommand(
      "show", "Every field of a settings file with its value, unit, range and meaning");
  show_cmd->add_option("which", o->which, "robot, optimizer, heuristic, sim, evolution or critic")
      ->required();
  show_cmd->add_option("--file", o->file, "The file (default: the shipped one)");
  show_cmd->callback([o] { runShow(*o); });
}

}  // namespace talon::cli
