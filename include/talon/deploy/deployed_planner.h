/// @file
/// The deployed planner (`subsec:deployment_generation`): the Online prior predicts the nominal
/// initialization, the optimizer refines it, and the critic accepts the result when it passes
/// (J <= tau_J) and its score reaches tau_EAC; otherwise the next initialization is the
/// prediction plus the next of a fixed set of perturbations (drawn once from the deploy seed in
/// the prior's normalized space, the same for every condition), up to max_calls optimizer
/// calls. If none is accepted, planning is unsuccessful (the attempts are still returned).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/critic/critic.h"
#include "talon/critic/features.h"
#include "talon/deploy/settings.h"
#include "talon/planner/initializer.h"
#include "talon/planner/pipeline.h"

namespace talon::deploy {

/// The fixed perturbations delta_1 .. delta_{max_calls - 1} of @p s in normalized units for a
/// prior output of @p dim entries (the nominal prediction is call 0, unperturbed).
std::vector<VecX> fixedPerturbations(const DeploySettings& s, int dim);

/// The deployed planner's initializations, one per call: call 0 is @p prior's prediction
/// ("online"), call k the prediction plus the fixed perturbation delta_k ("online+deltak").
/// Needs no critic (label collection flies exactly the candidates deployment would try).
std::vector<planner::PriorInitializer> deployCandidates(const planner::PriorInitializer& prior,
                                                        const DeploySettings& s);

/// One optimizer call of the deployed planner.
struct Attempt {
  int call = 0;                     ///< 0 = nominal, k = perturbation k
  planner::PlanResult plan;         ///< initialization and optimization
  VecX features;                    ///< Psi(c, z*) (when planned)
  critic::CriticEvaluation critic;  ///< the critic's verdict (when planned)
  bool accepted = false;            ///< passed and s >= tau_EAC
  std::string rejection;            ///< why not ("" when accepted)
  double critic_ms = 0.0;           ///< features + ensemble [ms]
};

/// Wall time of one deployed plan per stage [ms].
struct DeployTimings {
  double prior_ms = 0.0;   ///< the prediction (once)
  double solve_ms = 0.0;   ///< all optimizer calls
  double critic_ms = 0.0;  ///< all critic evaluations
  double total_ms = 0.0;   ///< the whole plan
};

/// The result of one deployed plan.
struct DeployResult {
  std::vector<Attempt> attempts;  ///< in call order
  int accepted = -1;              ///< index of the accepted attempt (-1: none)
  double tau = 0.0;               ///< tau_EAC used (NaN: no critic, J <= tau_J accepts)
  critic::HeadNames heads;        ///< the events the critic's heads judge (Critic::heads)
  DeployTimings timings;
  /// A trajectory was accepted.
  bool ok() const { return accepted >= 0; }
  /// Optimizer calls used.
  int calls() const { return static_cast<int>(attempts.size()); }
  /// The accepted attempt (ok() only).
  const Attempt& chosen() const { return attempts.at(accepted); }
};

/// What a deployed plan does besides the rule.
struct DeployOptions {
  bool inspect = false;    ///< run the 1 ms inspection of each candidate
  bool all_calls = false;  ///< make all max_calls attempts even after acceptance (studies)
};

/// The deployed planner. Immutable and thread-safe; each thread plans with its own workspace.
class DeployedPlanner {
 public:
  /// @p pipeline must outlive the planner. Without a critic (@p critic empty: a task whose
  /// executions showed no failure worth learning, the place's; docs/DECISIONS.md) a passing
  /// plan (J <= tau_J) is accepted.
  DeployedPlanner(const planner::Pipeline& pipeline, const planner::PriorInitializer& prior,
                  std::optional<critic::Critic> critic, const critic::ScoreSettings& score,
                  const DeploySettings& settings);

  /// Plans @p condition in @p workspace.
  DeployResult plan(const scene::Condition& condition, opt::Workspace& workspace,
                    const DeployOptions& options = {}) const;
  /// Features and critic verdict of an optimized z for @p condition (InputError without a
  /// critic).
  critic::CriticEvaluation judge(const scene::Condition& condition, const VecX& z,
                                 VecX* features = nullptr, bool gradient = false) const;
  /// The plan a deployed result hands on (to the trajectory file, the simulator, Python): the
  /// accepted attempt or, when none is accepted, the last one (for inspection), inspected at
  /// 1 ms; planned() is false when no attempt could be planned.
  planner::PlanResult delivered(const DeployResult& r) const;

  /// The critic (InputError without one).
  const critic::Critic& critic() const;
  bool hasCritic() const { return critic_.has_value(); }
  const critic::ScoreSettings& score() const { return score_; }
  const DeploySettings& settings() const { return settings_; }

  /// The initialization of every call.
  const std::vector<planner::PriorInitializer>& candidates() const { return candidates_; }
  double tau() const { return tau_; }
  int maxCalls() const { return settings_.max_calls; }

 private:
  const planner::Pipeline& pipeline_;
  std::vector<planner::PriorInitializer> candidates_;
  std::optional<critic::Critic> critic_;
  critic::ScoreSettings score_;
  DeploySettings settings_;
  std::optional<critic::FeatureMap> features_;  // with the critic
  double tau_ = 0.0;                            // tau_EAC (NaN without a critic)
};

/// Lines for people: each attempt's verdict, then the decision, the calls and the stage times
/// and whether @p delivered is usable.
std::string deploymentSummary(const DeployResult& r, const planner::PlanResult& delivered);

/// The report of a deployed plan: calls used, time per stage, and per attempt its
/// initialization, J, score, conservative probabilities and why it was rejected.
nlohmann::ordered_json deploymentJson(const DeployResult& r);

}  // namespace talon::deploy
