/// @file
/// Calibration of the pass test tau_J: the threshold on J that best agrees with the 1 ms
/// inspection's "usable" verdict over heuristic-initialized runs and perturbed heuristic runs
/// (which populate the not-usable side). The result is written into the optimizer file's
/// `calibration` section through the settings schema.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "talon/planner/pipeline.h"

namespace talon::planner {

/// What to calibrate on.
struct CalibrationSettings {
  int conditions = 300;       ///< sampled conditions, >= 10
  int perturbed = 2;          ///< perturbed heuristic runs per condition, >= 0
  double sigma_m = 0.15;      ///< platform-waypoint perturbation [m] (see Perturbation)
  std::uint64_t seed = 1000;  ///< condition seed (the perturbations use seed + 1)
  int threads = 1;            ///< worker threads (results do not depend on it)
  /// What tau_J bounds; none: the optimizer file's current choice.
  std::optional<opt::PassTest> test;
};

/// Throws ConfigError naming the field when @p s is out of range (conditions < 10, negative
/// perturbed runs, sigma not finite or outside [0, 10] m).
void checkCalibrationSettings(const CalibrationSettings& s);

/// One calibration run.
struct CalibrationRun {
  double objective = 0.0;  ///< the quantity the test bounds (J or its penalty part)
  bool usable = false;     ///< 1 ms inspection verdict
  bool heuristic = false;  ///< unperturbed heuristic initialization
  int iterations = 0;      ///< optimizer iterations
};

/// The outcome.
struct CalibrationResult {
  std::vector<CalibrationRun> runs;    ///< every run, condition-major
  double tau_J = 0.0;                  ///< chosen threshold (rounded to 0.1)
  double agreement_all = 0.0;          ///< agreement of (J <= tau_J) with usable, all runs
  double agreement_heuristic = 0.0;    ///< the same, heuristic runs
  int heuristic_runs = 0;              ///< how many heuristic runs
  double heuristic_usable_rate = 0.0;  ///< their usable fraction
  double usable_rate_all = 0.0;        ///< usable fraction of all runs
  double iterations_p25 = 0.0;         ///< 25th percentile of the usable heuristic runs' iterations
  opt::Calibration record;             ///< the config section to write
};

/// Runs the calibration; @p progress (may be empty) gets (done, total) conditions.
CalibrationResult calibrate(const Pipeline& pipeline, const CalibrationSettings& settings,
                            const std::function<void(int, int)>& progress = {});

/// The result's summary as JSON (tau_J, runs, usable rates, agreements, iterations).
nlohmann::ordered_json calibrationJson(const CalibrationResult& r);

/// Agreement of (J <= @p tau) with usable over @p runs (all, or the heuristic ones only).
double calibrationAgreement(const std::vector<CalibrationRun>& runs, double tau,
                            bool heuristic_only);

/// Rewrites the optimizer file @p path with @p record as its calibration section (the file is
/// re-emitted from the settings schema, every field with its documentation).
void writeCalibration(const std::string& path, const opt::Calibration& record);

}  // namespace talon::planner
