/// @file
/// Planning-and-execution study: sampled conditions planned by the pipeline from one
/// initializer and flown in the simulator; complete-success rate, failure reasons, and how many
/// trajectories that pass tau_J still fail physically (objective-task misalignment).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "talon/deploy/session.h"

namespace talon::experiments {

/// One planned and flown condition.
struct ExecutionRun {
  int index = 0;           ///< condition index (stream of the seed)
  bool planned = false;    ///< the initializer produced a guess
  bool passed = false;     ///< J <= tau_J
  double objective = 0.0;  ///< J
  sim::Outcome outcome;    ///< the rollout (simulation seed = condition index)
};

/// Plans @p conditions conditions of @p seed from @p init and flies each in @p session's
/// simulator, on @p threads threads (results do not depend on the thread count). @p progress
/// (may be empty) gets (done, total).
std::vector<ExecutionRun> runExecution(const deploy::Session& session,
                                       const planner::Initializer& init, int conditions,
                                       std::uint64_t seed, int threads,
                                       const std::function<void(int, int)>& progress = {});

/// The study's summary and runs as JSON, the first events named as @p task names them.
nlohmann::ordered_json executionJson(const std::vector<ExecutionRun>& runs, std::uint64_t seed,
                                     scene::TaskKind task);
/// The study's summary as a Markdown table.
std::string executionMarkdown(const std::vector<ExecutionRun>& runs, std::uint64_t seed,
                              scene::TaskKind task);

/// Rollout throughput of the simulator on planned trajectories.
struct RolloutThroughput {
  int rollouts = 0;                     ///< rollouts flown
  int threads = 0;                      ///< worker threads
  double wall_s = 0.0;                  ///< wall time of the rollouts (planning not included) [s]
  double simulated_s = 0.0;             ///< simulated time, all rollouts [s]
  double us_per_step_per_thread = 0.0;  ///< wall time per physics step and thread [us]
  int stopped_early = 0;                ///< rollouts that ended once decided
  std::vector<sim::Outcome> outcomes;   ///< per rollout, in order
};
/// Plans @p rollouts conditions of @p seed from the heuristic (not timed), then flies them on
/// @p threads threads and times the flights.
RolloutThroughput measureRolloutThroughput(const deploy::Session& session, int rollouts,
                                           std::uint64_t seed, int threads,
                                           const deploy::FlyOptions& options = {});
/// Full rollouts and the same trajectories flown as label collection flies them (stopped once
/// decided): throughput, the speed-up and whether every label agrees, as JSON (bench sim).
nlohmann::ordered_json rolloutThroughputJson(const deploy::Session& session, int rollouts,
                                             std::uint64_t seed, int threads);

}  // namespace talon::experiments
