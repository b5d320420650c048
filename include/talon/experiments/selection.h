/// @file
/// Candidate coverage and EAC selection (paper: Q2, `subsec:candidate_coverage_eac`) and the
/// EAC column of Q1. On fresh scenes (condition k of the seed flown with simulator seed k, the
/// pairing of `talon eval init`), the deployed planner's four candidates -- the Online
/// prediction and its fixed perturbations, each optimized -- are all scored and flown, and the
/// selection rules are read off the same flights:
///  - Online mean: the nominal candidate (one call);
///  - Cost-first K4: the lowest J of the four;
///  - EAC fixed K4: the highest score among those passing tau_J (any, if none passes);
///  - EAC deployed: the first candidate with J <= tau_J and s >= tau_EAC, in call order (none:
///    unsuccessful); its calls and planning time are those of the rule, not of all four;
///  - Oracle K4: any of the four completes.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/deploy/session.h"

namespace talon::experiments {

/// One candidate of a scene, optimized, scored and flown.
struct SelectionCandidate {
  bool planned = false, passed = false;
  double objective = 0.0, score = 0.0;
  double solve_ms = 0.0, critic_ms = 0.0;
  int iterations = 0;  ///< optimizer iterations of its call
  sim::Outcome outcome;
};

/// One scene.
struct SelectionScene {
  int index = 0;
  std::vector<SelectionCandidate> candidates;  ///< in call order
  int deployed = -1;                           ///< the rule's accepted candidate (-1: none)
  double prior_ms = 0.0;                       ///< the prediction
};

/// Plans and flies @p scenes scenes of @p seed on @p threads threads; @p progress gets
/// (done, total).
std::vector<SelectionScene> runSelection(const deploy::Session& session, int scenes,
                                         std::uint64_t seed, int threads,
                                         const std::function<void(int, int)>& progress = {});

/// The Q2 table (per rule: complete with its 95 % interval, mean calls, mean and p90 planning
/// time) and the Q1 EAC-deployed column (pass, contact, lift, complete, recovered and harmed
/// scenes against Online, analytical / rejected / physical failures) as JSON, beside the
/// paper's numbers for @p task (null where the paper gives none).
nlohmann::ordered_json selectionJson(const std::vector<SelectionScene>& scenes, std::uint64_t seed,
                                     double tau, scene::TaskKind task);
/// The same as Markdown tables beside the paper's numbers ("-" where it gives none).
std::string selectionMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
