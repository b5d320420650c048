/// @file
/// The waypoint-count study (paper: the waypoint-count figure of `subsec:trajectory_formulation`):
/// the same boundary configurations planned from the heuristic with 3, 5 and 7 intermediate
/// whole-body waypoints (M = 4, 6, 8 pieces, the grasp at the middle waypoint); the optimized
/// platform and end-effector paths, their objective and whether it passes tau_J (the figure fades
/// the ones that do not).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/planner/pipeline.h"

namespace talon::experiments {

/// Plans every condition with every count of intermediate waypoints (odd, >= 1).
nlohmann::ordered_json runWaypointCount(const planner::Pipeline& pipeline,
                                        const std::vector<scene::Condition>& conditions,
                                        const std::vector<int>& intermediate_waypoints,
                                        const std::function<void(int, int)>& progress = {});
/// The table as Markdown.
std::string waypointCountMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
