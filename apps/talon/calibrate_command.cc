#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/parallel.h"
#include "talon/planner/calibration.h"

namespace talon::cli {

namespace {

struct CalibrateOptions {
  planner::PlannerFiles files;
  planner::CalibrationSettings settings;
  int jobs = 0;
  bool write = false;
};

void runCalibrate(CalibrateOptions o) {
  planner::checkCalibrationSettings(o.settings);
  if (o.write) checkOutputs({o.files.optimizer});
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  o.settings.threads = threadCount(o.jobs);
  const planner::CalibrationResult r =
      planner::calibrate(pipeline, o.settings, Progress("calibrate"));
  std::cout << nlohmann::ordered_json{{"tau_J", r.tau_J},
                                      {"runs", r.runs.size()},
                                      {"heuristic_runs", r.heuristic_runs},
                                      {"heuristic_usable_rate", r.heuristic_usable_rate},
                                      {"usable_rate_all_runs", r.usable_rate_all},
                                      {"agreement_all_runs", r.agreement_all},
                                      {"agreement_heuristic_runs", r.agreement_heuristic},
                                      {"iterations_p25_usable_heuristic", r.iterations_p25}}
                   .dump(2)
            << std::endl;
  if (r.agreement_heuristic < 0.95)
    std::cerr << "calibrate: warning: agreement on heuristic runs is below 95 %\n";
  if (o.write) {
    planner::writeCalibration(o.files.optimizer, r.record);
    std::cout << "updated " << o.files.optimizer << "\n";
  }
}

}  // namespace

void registerCalibrateCommands(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* c = app.add_subcommand("calibrate", "Calibrate tau_J against the usable check");
  addPlannerOptions(c, &o->files);
  c->add_option("--conditions", o->settings.conditions, "Number of conditions");
  c->add_option("--seed", o->settings.seed, "Condition seed (keep it apart from evaluation seeds)");
  c->add_option("--perturbed", o->settings.perturbed, "Perturbed heuristic runs per condition");
  c->add_option("--sigma", o->settings.sigma_m, "Perturbation of the platform waypoints [m]");
  c->add_option("--test", o->settings.test,
                "What tau_J bounds: objective or penalties (default: the optimizer file's)");
  c->add_option("--jobs", o->jobs, "Threads (default: all cores; results do not depend on it)");
  c->add_flag("--write", o->write, "Write tau_J into the optimizer file's calibration section");
  c->callback([o] { runCalibrate(*o); });
}

}  // namespace talon::cli
