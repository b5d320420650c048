/// @file
/// Where execution feedback is introduced (paper: Q3, `subsec:execution_feedback_placement`).
/// On fresh scenes (condition k of the seed, flown with simulator seed k: the pairing of Q1 and
/// Q2) the Online prior and the priors that took execution outcomes into their learning -- GSD,
/// RIR, EGJE (`talon evolve --gate execution ...`) -- plan with one optimizer call each, and the
/// deployed planner (Online + EAC, <= 4 calls) plans as deployed; every executed trajectory is
/// flown. Reported per design: complete success with its 95 % interval, the change against
/// Online, mean calls, recoveries split by Online's failure (analytical: Online did not pass
/// tau_J; physical: it passed and failed when flown) and harms.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/deploy/session.h"
#include "talon/learn/execution_gate.h"

namespace talon::experiments {

/// One design's executed trajectory in one scene.
struct FeedbackRun {
  bool planned = false, passed = false, complete = false;
  int calls = 1;
  std::string failure;
};

/// Per scene, per design (the order of the designs given; EAC deployed last when a planner is
/// given).
struct FeedbackScenes {
  std::vector<std::string> designs;
  std::vector<std::vector<FeedbackRun>> runs;  ///< [design][scene]
};

/// Plans and flies @p scenes scenes of @p seed; @p designs[0] is the reference (Online); with
/// @p eac, the session's deployed planner last.
FeedbackScenes runFeedback(
    const deploy::Session& session,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& designs, bool eac,
    int scenes, std::uint64_t seed, int threads,
    const std::function<void(int, int)>& progress = {});

/// The simulator seeds of the execution gate: (kGateSeeds | candidate stream), disjoint from the
/// evaluation scenes' seeds 0 .. N.
inline constexpr std::uint64_t kGateSeeds = 0x5EEDull << 40;

/// The execution gate of the Q3 designs (GSD, EGJE; RIR with @p recovery_only): a candidate is
/// accepted when its optimized trajectory, flown by @p session (stopped once decided),
/// completes. Its name fingerprints the simulator settings and the scene file (a checkpoint of
/// a gated evolution depends on how candidates are flown).
learn::ExecutionGate executionGate(const deploy::Session& session, bool recovery_only);

/// The Q3 table as JSON (paper's numbers beside) and as Markdown.
nlohmann::ordered_json feedbackJson(const FeedbackScenes& s, std::uint64_t seed);
std::string feedbackMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
