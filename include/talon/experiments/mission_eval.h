/// @file
/// The robustness run of a mission (`talon eval mission FILE --runs N`, issue 24): the mission
/// flown on N simulator seeds (seed, seed + 1, ...), each a continuous flight; legs succeeded,
/// missions completed (95 % Wilson intervals), offsets at touch of the succeeded grasps and
/// placements (p50 / max), flight time (mean and interval), planning time per leg (p50 / p90),
/// the failing legs with their reasons, beside the paper's single real runs.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "talon/mission/run.h"

namespace talon::experiments {

/// The paper's real run of a mission (its section "Real-World Experiments").
struct PaperMission {
  int legs = 0;               ///< manipulation tasks
  double flight_s = 0.0;      ///< total time of the run [s]
  double offset_max_m = 0.0;  ///< every grasp's horizontal offset below this [m]
};
/// Collect the Boxes (8 legs, 68.84 s) and Cycle Grasp (12 legs, 72.48 s); both under 4 cm.
/// Null for another mission.
const PaperMission* paperMission(const std::string& name);

/// N flights of one mission.
struct MissionEval {
  std::string name, source;
  std::uint64_t seed = 0;
  int runs = 0;
  std::vector<mission::MissionReport> reports;  ///< run i with seed + i
};

/// Flies @p mission on @p runs seeds from @p seed on @p threads threads; @p progress receives
/// (done, total).
MissionEval evalMission(const mission::Mission& mission, const mission::MissionFiles& files,
                        std::uint64_t seed, int runs, int threads,
                        std::function<void(int, int)> progress = {});

/// The document: the summary (legs, missions, offsets, times, planning), the failures by leg
/// and reason, the paper's run, and every run's mission.json.
nlohmann::ordered_json missionEvalJson(const MissionEval& e);
/// The table for people (and RESULTS.md).
std::string missionEvalMarkdown(const MissionEval& e);

}  // namespace talon::experiments
