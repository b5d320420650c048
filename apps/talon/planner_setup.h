/// @file
/// Loading of the planner's inputs (robot, scene, optimizer and heuristic settings) shared by
/// the `plan`, `bench` and `experiment` subcommands.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "talon/init/heuristic.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"

namespace talon::cli {

/// Paths of the planner's input files, with the repository defaults.
struct PlannerFiles {
  std::string robot = robot::defaultRobotPath();        ///< robot file
  std::string scene = scene::defaultScenePath();        ///< scene file
  std::string optimizer = opt::defaultOptimizerPath();  ///< optimizer + heuristic file

  /// Adds --robot, --scene and --optimizer options to @p app.
  void addOptions(CLI::App* app);
};

/// The loaded inputs.
struct PlannerSetup {
  robot::RobotParams robot;
  scene::Scene scene;
  opt::OptimizerSettings optimizer;
  init::HeuristicSettings heuristic;

  /// Loads and validates all files; throws ConfigError naming the file and the field.
  static PlannerSetup load(const PlannerFiles& files);
};

}  // namespace talon::cli
