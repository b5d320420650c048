#include "talon/planner/calibration.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"

namespace talon::planner {

void checkCalibrationSettings(const CalibrationSettings& s) {
  const FieldCheck c("calibration options");
  c.require(s.conditions >= 10, "conditions (--conditions)", "must be >= 10");
  c.require(s.perturbed >= 0, "perturbed (--perturbed)", "must be >= 0");
  c.inRange("sigma_m (--sigma)", s.sigma_m, 0.0, 10.0);
}

double calibrationAgreement(const std::vector<CalibrationRun>& runs, double tau,
                            bool heuristic_only) {
  int n = 0, ok = 0;
  for (const CalibrationRun& r : runs)
    if (!heuristic_only || r.heuristic) {
      ++n;
      ok += ((r.objective <= tau) == r.usable);
    }
  return n > 0 ? static_cast<double>(ok) / n : 1.0;
}

CalibrationResult calibrate(const Pipeline& pipeline, const CalibrationSettings& s,
                            const std::function<void(int, int)>& progress) {
  checkCalibrationSettings(s);
  const opt::PassTest test = s.test.value_or(pipeline.optimizer().calibration.test);
  const bool penalties = test == opt::PassTest::kPenalties;
  const std::unique_ptr<Initializer> heuristic = pipeline.heuristic();
  Perturbation perturbation;
  perturbation.space = Perturbation::Space::kPhysical;
  perturbation.sigma = s.sigma_m;
  const PerturbedInitializer perturbed(*heuristic, perturbation, pipeline.layout());

  std::vector<std::vector<CalibrationRun>> per_condition(s.conditions);
  ProgressTicker ticker(s.conditions, progress);
  parallelFor(
      s.conditions, s.threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& workspace, int k) {
        const scene::Condition c = pipeline.sampleCondition(s.seed, k);
        const InitResult base = heuristic->initialize(c);
        if (base.ok) {
          Rng rng = Rng::forStream(s.seed + 1, k);
          for (int p = 0; p <= s.perturbed; ++p) {
            const InitResult guess = p == 0 ? base : perturbed.perturb(base, rng);
            const PlanResult r = pipeline.planFrom(c, guess, workspace);
            per_condition[k].push_back(
                {penalties ? r.optimization.penalty_objective : r.optimization.objective,
                 r.usable(), p == 0, r.optimization.iterations});
          }
        }
        ticker.tick();
      });
  CalibrationResult out;
  for (const auto& runs : per_condition)
    out.runs.insert(out.runs.end(), runs.begin(), runs.end());
  if (out.runs.empty()) throw InputError("calibration: no condition could be initialized");

  // Candidate thresholds: midpoints between consecutive sorted objectives.
  std::vector<double> js;
  for (const CalibrationRun& r : out.runs)
    if (std::isfinite(r.objective)) js.push_back(r.objective);
  if (js.empty()) throw InputError("calibration: every run has a non-finite objective");
  std::sort(js.begin(), js.end());
  double best_tau = js.back() * 1.01, best = -1.0;
  for (std::size_t i = 0; i < js.size(); ++i) {
    const double tau = i + 1 < js.size() ? 0.5 * (js[i] + js[i + 1]) : js[i] * 1.01;
    const double a = calibrationAgreement(out.runs, tau, false);
    if (a > best + 1e-12) {
      best = a;
      best_tau = tau;
    }
  }
  out.tau_J = std::round(best_tau * 10.0) / 10.0;
  out.agreement_all = calibrationAgreement(out.runs, out.tau_J, false);
  out.agreement_heuristic = calibrationAgreement(out.runs, out.tau_J, true);
  std::vector<double> iterations;
  int usable_h = 0, usable_all = 0;
  for (const CalibrationRun& r : out.runs) {
    usable_all += r.usable;
    if (!r.heuristic) continue;
    ++out.heuristic_runs;
    if (r.usable) {
      ++usable_h;
      iterations.push_back(r.iterations);
    }
  }
  std::sort(iterations.begin(), iterations.end());
  out.iterations_p25 = iterations.empty() ? 0.0 : iterations[iterations.size() / 4];
  out.heuristic_usable_rate = static_cast<double>(usable_h) / std::max(1, out.heuristic_runs);
  out.usable_rate_all = static_cast<double>(usable_all) / out.runs.size();

  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  out.record.test = test;
  out.record.tau_J = out.tau_J;
  out.record.method = fmt::format(
      "tau_J maximizes the agreement of ({} <= tau_J) with the 1 ms usable check over {} runs: "
      "heuristic-initialized runs on {} conditions (seed {}) and {} perturbed heuristic runs per "
      "condition (sigma {} m on platform waypoints, 0.2 sigma on the arm, 30 % log-normal on "
      "durations).",
      penalties ? "J minus jerk energy and rho T" : "J", out.runs.size(), s.conditions, s.seed,
      s.perturbed, s.sigma_m);
  out.record.agreement_all_runs = std::round(out.agreement_all * 1e4) / 1e4;
  out.record.agreement_heuristic_runs = std::round(out.agreement_heuristic * 1e4) / 1e4;
  out.record.command = fmt::format(
      "talon calibrate --conditions {} --seed {} --perturbed {} --sigma {} --test {} --write",
      s.conditions, s.seed, s.perturbed, s.sigma_m, enumName(test));
  out.record.date = date;
  return out;
}

void writeCalibration(const std::string& path, const opt::Calibration& record) {
  opt::OptimizerSettings settings = opt::loadOptimizerSettings(path);
  settings.calibration = record;
  settings.validate(path);
  writeFileAtomic(path, opt::OptimizerSettings::schema().yaml(settings, opt::kOptimizerFileHeader));
}

nlohmann::ordered_json calibrationJson(const CalibrationResult& r) {
  return {{"tau_J", r.tau_J},
          {"runs", r.runs.size()},
          {"heuristic_runs", r.heuristic_runs},
          {"heuristic_usable_rate", r.heuristic_usable_rate},
          {"usable_rate_all_runs", r.usable_rate_all},
          {"agreement_all_runs", r.agreement_all},
          {"agreement_heuristic_runs", r.agreement_heuristic},
          {"iterations_p25_usable_heuristic", r.iterations_p25}};
}

}  // namespace talon::planner
