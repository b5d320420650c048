/// @file
/// The inspection: re-checks an optimized trajectory on a fine uniform re-sampling (e.g. 1 ms),
/// independent of the optimizer's sample points, against the same residual terms the optimizer
/// penalizes (residual.h): every term's physical measure becomes a named check, and the
/// trajectory is "usable" when every check passes (grasp errors at t_g within UsableCriteria,
/// every limit within limit_tolerance, no collision).
#pragma once

#include <string>
#include <vector>

#include "talon/opt/optimizer.h"
#include "talon/opt/problem.h"

namespace talon::opt {

/// One check's result.
struct CheckResult {
  CheckSpec spec;       ///< what it checks
  double value = 0.0;   ///< its worst value (see CheckKind)
  bool passed = false;  ///< within its limit
};

/// What the re-sampling found. Ratios are value / limit (<= 1 within the limit); clearances
/// are distances beyond the physical contact (>= 0 = no collision; the planner's safety margin
/// is not included).
struct TrajectoryReport {
  GraspErrors grasp;                ///< errors at t_g
  double grasp_time_s = 0.0;        ///< t_g [s]
  double duration_s = 0.0;          ///< total duration [s]
  std::vector<CheckResult> checks;  ///< the grasp terms' then the sampled terms', by rank
  double worst_limit_ratio = 0.0;   ///< the largest ratio check (kRatio)
  bool usable = false;              ///< every check passes
  std::string failure;              ///< the first failing check by rank ("" if usable)

  /// The check named @p key (nullptr when the model has none).
  const CheckResult* check(const std::string& key) const;
};

/// Re-samples the trajectory of (@p condition, @p z) every @p dt_s seconds (and at t_g) and
/// checks it against @p model's terms.
TrajectoryReport inspect(const ProblemModel& model, const scene::Condition& condition,
                         const VecX& z, double dt_s = 1e-3, const UsableCriteria& criteria = {});

}  // namespace talon::opt
