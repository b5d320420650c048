/// @file
/// Planning-and-execution study (issue 4): conditions planned from the heuristic, optimized,
/// and flown in the simulator; complete-success rate, failure reasons, and how many
/// trajectories that pass tau_J still fail physically (objective-task misalignment).
#pragma once

#include <functional>
#include <vector>

#include "talon/init/heuristic.h"
#include "talon/opt/settings.h"
#include "talon/sim/simulator.h"

namespace talon::experiments {

/// One planned and flown condition.
struct ExecutionRun {
  int index = 0;           ///< condition index (stream of the seed)
  bool planned = false;    ///< the heuristic produced an initialization
  bool passed = false;     ///< J <= tau_J
  double objective = 0.0;  ///< J
  sim::Outcome outcome;    ///< the rollout (simulation seed = condition index)
};

/// Plans @p conditions conditions of @p seed and flies each, on @p threads threads (results
/// do not depend on the thread count). @p progress (may be empty) gets (done, total).
std::vector<ExecutionRun> runExecution(const robot::RobotParams& robot, const scene::Scene& scene,
                                       const opt::OptimizerSettings& optimizer,
                                       const init::HeuristicSettings& heuristic,
                                       const sim::SimSettings& sim, int conditions,
                                       std::uint64_t seed, int threads,
                                       const std::function<void(int, int)>& progress = {});

}  // namespace talon::experiments
