/// @file
/// Output formats of a rollout: the outcome as JSON and the per-step log as CSV (read by
/// tools/plot_rollout.py and the viewer).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "talon/sim/simulator.h"

namespace talon::sim {

/// The outcome of flying @p trajectory (a file name, for the record) with @p seed.
nlohmann::ordered_json outcomeJson(const Outcome& outcome, const std::string& trajectory,
                                   std::uint64_t seed);

/// The log as CSV, one row per logged instant, with a header line.
std::string logCsv(const std::vector<LogRow>& log);

}  // namespace talon::sim
