/// @file
/// Planning many sampled conditions with one initializer, and the statistics every report of
/// the planner uses (`talon bench plan`, `talon eval init`, the offline dataset): pass and usable
/// rates, their agreement, objective, iterations, stage times and grasp errors.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "talon/planner/pipeline.h"

namespace talon::planner {

/// Plans conditions 0 .. n-1 of @p seed from @p init on @p threads threads (results do not
/// depend on the thread count); @p progress (may be empty) gets (done, total).
std::vector<PlanResult> planConditions(const Pipeline& pipeline, const Initializer& init,
                                       std::uint64_t seed, int n, int threads,
                                       const PlanOptions& options = {},
                                       const std::function<void(int, int)>& progress = {});

/// p50 / p90 / p99 of one quantity.
struct Quantiles {
  double p50 = 0.0, p90 = 0.0, p99 = 0.0;
};

/// Statistics of a set of plans (medians over the planned ones, rates over all).
struct PlanSummary {
  int conditions = 0;         ///< plans attempted
  int init_failures = 0;      ///< no initial guess
  int passed = 0;             ///< J <= tau_J
  int usable = 0;             ///< usable by the inspection
  int agree = 0;              ///< passed == usable (planned runs)
  int passed_not_usable = 0;  ///< passed but not usable
  Quantiles objective, iterations, solve_ms, init_ms, inspect_ms;
  Quantiles position_m, velocity_m_s, thrust_direction_deg;  ///< grasp errors
  std::vector<double> objectives, iteration_counts;          ///< per planned run

  double passRate() const { return conditions > 0 ? static_cast<double>(passed) / conditions : 0; }
  double usableRate() const {
    return conditions > 0 ? static_cast<double>(usable) / conditions : 0;
  }
  /// Agreement of "passed" with "usable" over the planned runs.
  double agreement() const;
};
/// Summarizes @p plans.
PlanSummary summarize(const std::vector<PlanResult>& plans);
/// The summary as JSON (without the per-run lists).
nlohmann::ordered_json summaryJson(const PlanSummary& summary);
/// One JSON object per plan (index, objective, iterations, times, passed, usable, status, failure).
nlohmann::ordered_json runsJson(const std::vector<PlanResult>& plans);

}  // namespace talon::planner
