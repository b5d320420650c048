/// @file
/// From execution assessment to grasping cost (paper: Q5, `subsec:execution_aligned_cost`). On
/// fresh scenes (condition k of the seed, flown with simulator seed k) the Online prediction is
/// optimized twice -- with the prescribed position / velocity / orientation terms (PVO,
/// `eq:pvo_grasping_cost`) and with the frozen critic's energy in their place (EAC cost,
/// `eq:eac_grasping_cost`) -- and both results are flown. Reported: complete success with 95 %
/// intervals, the pass rate (the generic requirements both formulations keep), median optimization
/// time and iterations, the planned grasp errors (the PVO requirements), recoveries and harms by
/// the PVO failure type, the per-head scores log sigmoid(l~_h) of both trajectories under the same
/// frozen critic, and the contribution of each feature group to the score change of the recoveries
/// (integrated gradients along the straight line from the PVO to the EAC features, which sum to the
/// change).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/critic/grasp_cost.h"
#include "talon/deploy/session.h"

namespace talon::experiments {

/// One formulation's result in one scene.
struct GraspCostRun {
  bool planned = false, passed = false;
  double solve_ms = 0.0;
  int iterations = 0;
  opt::GraspErrors grasp;      ///< planned end-effector errors at t_g
  VecX features;               ///< Psi(c, z*)
  Vec3 scores = Vec3::Zero();  ///< log sigmoid(l~_h), contact / lift / complete
  double score = 0.0;          ///< s = -E
  sim::Outcome outcome;
};

/// One scene: the PVO and the EAC-cost result from the same initialization.
struct GraspCostScene {
  int index = 0;
  GraspCostRun pvo, eac;
};

/// Runs @p scenes scenes of @p seed from @p init with the session's prescribed and learned
/// grasping costs, on @p threads threads; @p progress gets (done, total).
std::vector<GraspCostScene> runGraspCost(const deploy::Session& session,
                                         const planner::Initializer& init, int scenes,
                                         std::uint64_t seed, int threads,
                                         const std::function<void(int, int)>& progress = {});

/// The feature groups of the contribution analysis ("platform waypoints", "pre: platform
/// velocity", ...) and, per feature of @p layout, its group index (-1: the fixed condition).
std::vector<std::string> featureGroups(const critic::FeatureLayout& layout,
                                       std::vector<int>* group_of);

/// Integrated gradients of the score s from @p from to @p to (@p steps midpoint steps): one
/// contribution per feature, summing to about s(to) - s(from).
VecX scoreAttribution(const critic::Critic& critic, const critic::ScoreSettings& score,
                      const VecX& from, const VecX& to, int steps = 16);

/// The Q5 tables and figure data as JSON (per-scene records included).
nlohmann::ordered_json graspCostJson(const std::vector<GraspCostScene>& scenes,
                                     const critic::EacGraspCost& cost,
                                     const critic::ScoreSettings& score, std::uint64_t seed);
/// The same as Markdown beside the paper's numbers.
std::string graspCostMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
