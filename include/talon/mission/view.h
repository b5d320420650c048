/// @file
/// The viewer page of a whole mission (`talon mission --out DIR` writes DIR/view.html): the
/// world, the robot flown through every leg (its reference as the "planned" path), the flown
/// end-effector path coloured by leg, and every object moving as the flight moved it.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "talon/mission/run.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/log.h"

namespace talon::mission {

/// The page's data ("format": "talon-view", as view::viewData's, with "legs" and "objects").
nlohmann::ordered_json missionViewData(const robot::RobotParams& robot, const Mission& mission,
                                       const MissionReport& report,
                                       const std::vector<sim::LogRow>& log,
                                       const ObjectPaths& paths, const std::string& title);

/// The self-contained HTML page (view::viewPage with the build's template and bundle; InputError
/// naming a missing viewer file).
std::string missionPage(const nlohmann::ordered_json& data);

}  // namespace talon::mission
