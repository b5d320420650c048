#include "planner_setup.h"

#include "talon/core/config.h"

namespace talon::cli {

void PlannerFiles::addOptions(CLI::App* app) {
  app->add_option("--scene", scene, "Scene file (YAML)")->capture_default_str();
  app->add_option("--robot", robot, "Robot file (YAML)")->capture_default_str();
  app->add_option("--optimizer", optimizer, "Optimizer and heuristic settings (YAML)")
      ->capture_default_str();
}

PlannerSetup PlannerSetup::load(const PlannerFiles& files) {
  PlannerSetup s;
  s.robot = robot::loadRobotParams(files.robot);
  s.scene = scene::loadScene(files.scene);
  s.optimizer = opt::loadOptimizerSettings(files.optimizer);
  YamlReader reader = YamlReader::fromFile(files.optimizer);
  YamlReader h = reader.child("heuristic");
  init::readHeuristicSettings(h, s.heuristic);
  s.heuristic.validate(files.optimizer);
  return s;
}

}  // namespace talon::cli
