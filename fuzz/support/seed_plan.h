/// @file
/// The one real plan the harnesses and the seed writer share: the heuristic's plan for a fixed
/// condition from the shipped configuration, and its trajectory as `talon simulate` reads it.
/// Planning is deterministic, so fuzz_make_seeds and a harness that needs the trajectory a seed
/// log was flown on (rollout_csv) compute the same one.
#pragma once

#include <string>

#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"

namespace talon::fuzz {

/// The condition of the seed plan (local frame).
scene::Condition seedCondition();

/// The heuristic's plan for seedCondition(); throws std::runtime_error when it fails.
planner::PlanResult seedPlan(const planner::Pipeline& pipeline);

/// The seed plan written to @p path at @p rate_hz and read back as `talon simulate` reads it.
planner::TrajectoryFile seedTrajectory(const planner::Pipeline& pipeline, const std::string& path,
                                       double rate_hz = 100.0);

}  // namespace talon::fuzz
