// The settings: `talon config show` and `talon calibrate` (tau_J).
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/parallel.h"
#include "talon/planner/calibration.h"

namespace talon::cli {

void registerSettingsCommands(CLI::App& app) {
  auto which = std::make_shared<std::string>(), file = std::make_shared<std::string>();
  CLI::App* config = app.add_subcommand("config", "Settings files");
  config->require_subcommand(1);
  CLI::App* show = config->add_subcommand(
      "show", "Every field of a settings file with its value, unit, range and meaning");
  show->add_option("which", *which, "robot, optimizer, heuristic, sim, evolution, critic or deploy")
      ->required();
  show->add_option("--file", *file, "The file (default: the shipped one)");
  show->callback([which, file] { std::cout << deploy::settingsTable(*which, *file); });

  struct Options {
    deploy::SessionFiles files;
    planner::CalibrationSettings settings;
    int jobs = 0;
    bool write = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand("calibrate", "Calibrate tau_J against the usable check");
  addSessionOptions(c, &o->files, kPlannerFiles);
  c->add_option("--conditions", o->settings.conditions, "Number of conditions");
  c->add_option("--seed", o->settings.seed, "Condition seed (keep it apart from evaluation seeds)");
  c->add_option("--perturbed", o->settings.perturbed, "Perturbed heuristic runs per condition");
  c->add_option("--sigma", o->settings.sigma_m, "Perturbation of the platform waypoints [m]");
  addChoice(c, "--test", &o->settings.test,
            "What tau_J bounds (default: the optimizer file's choice)");
  c->add_option("--jobs", o->jobs, "Threads (default: all cores; results do not depend on it)");
  c->add_flag("--write", o->write, "Write tau_J into the optimizer file's calibration section");
  c->callback([o] {
    planner::checkCalibrationSettings(o->settings);
    const std::string& optimizer = o->files.planner.optimizer;
    if (o->write) checkOutputs({optimizer});
    planner::CalibrationSettings s = o->settings;
    s.threads = threadCount(o->jobs);
    const deploy::Session session(o->files);
    const planner::CalibrationResult r =
        planner::calibrate(session.pipeline(), s, Progress("calibrate"));
    std::cout << planner::calibrationJson(r).dump(2) << std::endl;
    if (r.agreement_heuristic < 0.95)
      std::cerr << "calibrate: warning: agreement on heuristic runs is below 95 %\n";
    if (o->write) {
      // The record names the command as it was run (its --task and file options too).
      opt::Calibration record = r.record;
      record.command = invocation();
      planner::writeCalibration(optimizer, record);
      std::cout << "updated " << optimizer << "\n";
    }
  });
}

}  // namespace talon::cli
