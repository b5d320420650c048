/// @file
/// The trajectory file written by `talon plan` (and read by `talon simulate`, the plotter and
/// `--init FILE`): the condition, z, the result and 100 Hz samples, plus the scene geometry
/// for plotting.
#pragma once

#include <nlohmann/json.hpp>

#include "talon/init/heuristic.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"

namespace talon::cli {

/// Builds the JSON document of a planned trajectory. @p heuristic may be null.
nlohmann::ordered_json trajectoryJson(const opt::WholeBodyProblem& problem,
                                      const opt::OptimizationResult& result,
                                      const opt::TrajectoryReport& report, double init_ms,
                                      const init::HeuristicResult* heuristic,
                                      double sample_rate_hz = 100.0);

/// Reads z from a trajectory (or any JSON with a "z" array) file; throws InputError.
VecX readZ(const std::string& path, int expected_size);

}  // namespace talon::cli
