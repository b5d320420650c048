/// @file
/// The studies as the command line, reproduce and Python run them: each takes the session and
/// a request and returns an Evaluation (the JSON record, its Markdown table, the plotter of its
/// figure), so that a command only parses options and writes the result.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "talon/deploy/session.h"
#include "talon/experiments/consistency.h"
#include "talon/experiments/landscape.h"

namespace talon::experiments {

/// Progress of a study: (stage, done, total), one bar per stage name.
using StudyProgress = std::function<void(const std::string& stage, int done, int total)>;

/// The common inputs of the sampled-condition studies.
struct EvalRequest {
  EvalRequest(int conditions_ = 2000, std::uint64_t seed_ = 900)
      : conditions(conditions_), seed(seed_) {}
  int conditions;          ///< scenes (condition k of the seed, simulator seed k)
  std::uint64_t seed;      ///< condition seed
  int threads = 1;         ///< worker threads (results do not depend on it)
  StudyProgress progress;  ///< may be empty
};

/// A study's result as it is written: OUT.json, OUT.md beside it, and OUT.png drawn from the
/// JSON by tools/<plotter> ("" when the study has no figure).
struct Evaluation {
  nlohmann::ordered_json json;
  std::string markdown;
  std::string plotter;
};

/// The files an Evaluation is written to: OUT.json, and OUT.md and OUT.png beside it.
struct EvaluationFiles {
  std::string json, markdown, figure;
};
/// Checks, before any work, that @p out ends in ".json", that it and its .md / .png siblings can
/// be written (their folder is created) and that none of them is one of @p inputs
/// (talon::refuseOverlappingFiles); throws InputError otherwise.
EvaluationFiles evaluationFiles(const std::string& out, const std::vector<NamedPath>& inputs);
/// Writes @p e to @p files: the JSON, the Markdown and, when it has a plotter, the figure.
void writeEvaluation(const EvaluationFiles& files, const Evaluation& e);

/// Q1 (`talon eval init`): the named initializers (heuristic, offline, online) on the same
/// conditions, optionally flown.
Evaluation evalInit(const deploy::Session& session, const EvalRequest& request,
                    const std::vector<std::string>& methods, const std::string& offline_prior,
                    bool fly);
/// Q2 (`talon eval select`): the selection rules on the deployed planner's four candidates.
Evaluation evalSelect(const deploy::Session& session, const EvalRequest& request);
/// Q3 (`talon eval feedback`): Online, GSD, RIR, EGJE (one call each) and EAC deployed.
struct FeedbackPriors {
  std::string gsd, rir, egje;  ///< the Q3 priors (models/prior-{gsd,rir,egje}.safetensors)
};
Evaluation evalFeedback(const deploy::Session& session, const EvalRequest& request,
                        const FeedbackPriors& priors);
/// Q4 (`talon eval consistency`): the three consistency studies (no simulator).
Evaluation evalConsistency(const deploy::Session& session, const std::vector<std::string>& methods,
                           const std::string& offline_prior, ConsistencyOptions options,
                           const StudyProgress& progress = {});
/// Q5 (`talon eval grasp-cost`): PVO vs the EAC grasping cost from the same Online prediction.
Evaluation evalGraspCost(const deploy::Session& session, const EvalRequest& request);
/// The landscape study (`talon experiment landscape`).
Evaluation evalLandscape(const deploy::Session& session, const scene::Condition& condition,
                         const LandscapeSettings& settings, const StudyProgress& progress = {});
/// Plan and fly (`talon experiment execution`): success rate and failure reasons of @p init.
Evaluation evalExecution(const deploy::Session& session, const EvalRequest& request,
                         const deploy::InitSpec& init);
/// The planning budget (`talon eval budget`): pass rate and median J of @p methods under each
/// iteration cap in @p caps (empty: defaultBudgetCaps()).
Evaluation evalBudget(const deploy::Session& session, const EvalRequest& request,
                      std::vector<int> caps, const std::vector<std::string>& methods,
                      const std::string& offline_prior);
/// The waypoint count (`talon experiment waypoints`): 3 / 5 / 7 intermediate waypoints.
Evaluation evalWaypoints(const deploy::Session& session, const EvalRequest& request,
                         const std::vector<int>& counts);

}  // namespace talon::experiments
