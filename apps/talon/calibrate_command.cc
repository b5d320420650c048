#include <fmt/format.h>

#include <algorithm>
#include <ctime>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/rng.h"
#include "talon/opt/inspection.h"

namespace talon::cli {

namespace {

struct CalibrateOptions {
  PlannerFiles files;
  int conditions = 300;
  int perturbed = 2;
  double sigma_m = 0.15;
  std::uint64_t seed = 1000;
  bool write = false;
};

struct Run {
  double objective;
  bool usable;
  bool heuristic;  // unperturbed heuristic initialization
  int iterations;
};

/// Agreement of "J <= tau" with "usable" over the runs selected by @p pick.
template <class Pick>
double agreement(const std::vector<Run>& runs, double tau, Pick pick) {
  int n = 0, ok = 0;
  for (const Run& r : runs)
    if (pick(r)) {
      ++n;
      ok += ((r.objective <= tau) == r.usable);
    }
  return n > 0 ? static_cast<double>(ok) / n : 1.0;
}

void runCalibrate(const CalibrateOptions& o) {
  if (o.conditions < 10) throw InputError("--conditions must be >= 10");
  if (o.perturbed < 0) throw InputError("--perturbed must be >= 0");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  opt::WholeBodyProblem problem(setup.robot, setup.scene, setup.optimizer);
  const init::HeuristicInitializer heuristic(setup.robot, setup.scene, setup.heuristic,
                                             setup.optimizer.pieces,
                                             setup.optimizer.grasp_waypoint);
  std::vector<Run> runs;
  for (int k = 0; k < o.conditions; ++k) {
    problem.setCondition(scene::sampleCondition(setup.scene.conditions, o.seed, k));
    const init::HeuristicResult h = heuristic.initialize(problem.start(), problem.end());
    if (!h.ok) continue;
    Rng rng = Rng::forStream(o.seed + 1, k);
    for (int p = 0; p <= o.perturbed; ++p) {
      VecX z0 = h.z;
      if (p > 0) {  // a perturbed heuristic: populates the non-usable side of the threshold
        for (int i = 0; i < 30; ++i)
          z0[i] += o.sigma_m * rng.normal() * (i % 6 < 3 ? 1.0 : 0.2);
        for (int i = 30; i < 36; ++i)
          z0[i] *= std::exp(0.3 * rng.normal());
      }
      const opt::OptimizationResult r = opt::optimize(problem, z0);
      const opt::TrajectoryReport rep = opt::inspect(problem, r.z, 1e-3);
      runs.push_back({r.objective, rep.usable, p == 0, r.iterations});
    }
    std::cerr << fmt::format("\rcalibrate: {}/{} conditions", k + 1, o.conditions) << std::flush;
  }
  std::cerr << "\n";
  // Candidate thresholds: midpoints between consecutive sorted objectives.
  std::vector<double> js;
  for (const Run& r : runs)
    if (std::isfinite(r.objective)) js.push_back(r.objective);
  std::sort(js.begin(), js.end());
  double best_tau = js.back() * 1.01, best = -1.0;
  auto all = [](const Run&) { return true; };
  for (std::size_t i = 0; i + 1 <= js.size(); ++i) {
    const double tau = i + 1 < js.size() ? 0.5 * (js[i] + js[i + 1]) : js[i] * 1.01;
    const double a = agreement(runs, tau, all);
    if (a > best + 1e-12) {
      best = a;
      best_tau = tau;
    }
  }
  const double tau_J = std::round(best_tau * 10.0) / 10.0;
  const double heuristic_agreement =
      agreement(runs, tau_J, [](const Run& r) { return r.heuristic; });
  std::vector<double> iters;
  int usable_h = 0, n_h = 0;
  for (const Run& r : runs)
    if (r.heuristic) {
      ++n_h;
      if (r.usable) {
        ++usable_h;
        iters.push_back(r.iterations);
      }
    }
  std::sort(iters.begin(), iters.end());
  const int tau_iter =
      iters.empty() ? setup.optimizer.tau_iter : static_cast<int>(iters[iters.size() / 4]);
  int usable_all = 0;
  for (const Run& r : runs)
    usable_all += r.usable;

  nlohmann::ordered_json out{
      {"tau_J", tau_J},
      {"tau_iter", tau_iter},
      {"runs", runs.size()},
      {"heuristic_runs", n_h},
      {"heuristic_usable_rate", static_cast<double>(usable_h) / std::max(1, n_h)},
      {"usable_rate_all_runs", static_cast<double>(usable_all) / runs.size()},
      {"agreement_all_runs", agreement(runs, tau_J, all)},
      {"agreement_heuristic_runs", heuristic_agreement}};
  std::cout << out.dump(2) << std::endl;
  if (heuristic_agreement < 0.95)
    std::cerr << "calibrate: warning: agreement on heuristic runs is below 95 %\n";
  if (o.write) {
    std::string text = readFile(o.files.optimizer);
    const std::size_t at = text.find("\ncalibration:");
    if (at == std::string::npos)
      throw InputError(o.files.optimizer + ": no calibration section to update");
    char date[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    text = text.substr(0, at + 1) +
           fmt::format(
               "calibration:                     # written by `talon calibrate --write`; see "
               "docs/RESULTS.md\n"
               "  tau_J: {}\n"
               "  tau_iter: {}\n"
               "  method: >-\n"
               "    tau_J maximizes the agreement of (J <= tau_J) with the 1 ms usable check over "
               "{} runs:\n"
               "    heuristic-initialized runs on {} conditions (seed {}) and {} perturbed "
               "heuristic runs per\n"
               "    condition (sigma {} m on platform waypoints, 0.2 sigma on the arm, 30 % "
               "log-normal on\n"
               "    durations); tau_iter is the 25th percentile of iterations of the usable "
               "heuristic runs.\n"
               "  agreement: {{all_runs: {:.4f}, heuristic_runs: {:.4f}}}\n"
               "  command: talon calibrate --conditions {} --seed {} --perturbed {} --write\n"
               "  date: {}\n",
               tau_J, tau_iter, runs.size(), o.conditions, o.seed, o.perturbed, o.sigma_m,
               agreement(runs, tau_J, all), heuristic_agreement, o.conditions, o.seed, o.perturbed,
               date);
    writeFileAtomic(o.files.optimizer, text);
    std::cout << "updated " << o.files.optimizer << "\n";
  }
}

}  // namespace

void registerCalibrateCommands(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* c =
      app.add_subcommand("calibrate", "Calibrate tau_J and tau_iter against the usable check");
  o->files.addOptions(c);
  c->add_option("--conditions", o->conditions, "Number of conditions")->capture_default_str();
  c->add_option("--seed", o->seed, "Condition seed (keep it apart from evaluation seeds)")
      ->capture_default_str();
  c->add_option("--perturbed", o->perturbed, "Perturbed heuristic runs per condition")
      ->capture_default_str();
  c->add_option("--sigma", o->sigma_m, "Perturbation of the platform waypoints [m]")
      ->capture_default_str();
  c->add_flag("--write", o->write, "Write tau_J and tau_iter into the optimizer file");
  c->callback([o] { runCalibrate(*o); });
}

}  // namespace talon::cli
