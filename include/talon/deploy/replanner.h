/// @file
/// Receding-horizon replanning for a moving object (issue 25): what the robot runs, and what
/// the simulator drives through sim::Replanner. From the object's observations it estimates
/// the object's position and velocity (a least-squares line over the last estimate_window_s),
/// predicts the grasp point at constant velocity and plans to it; every 1 / replan_rate_hz it
/// plans again from the reference's state at the switch time (platform and end effector:
/// position, velocity and acceleration, so the new reference is continuous to the second
/// derivative), warm-started from the previous solution shifted in time, with the prior as the
/// fallback; a replan whose solve overruns replan_deadline_s is late and dropped, as is one that
/// fails the pass test (the previous reference flies on); none switches in later than
/// replan_stop_before_s before the grasp time. The first plan (at t = 0, the robot hovering at
/// the start) is the deployed planner's: the prior's prediction and its fixed perturbations,
/// the first that passes. With replanning off it is the only plan (open loop).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "talon/deploy/session.h"
#include "talon/deploy/settings.h"
#include "talon/planner/initializer.h"
#include "talon/planner/pipeline.h"
#include "talon/sim/simulator.h"

namespace talon::deploy {

/// The object's state from observations: position at the time asked and velocity (horizontal).
struct ObjectEstimate {
  bool ok = false;          ///< at least two observations in the window
  Vec3 p_W = Vec3::Zero();  ///< centre at the time asked [m]
  Vec3 v_W = Vec3::Zero();  ///< velocity, z 0 (the object rides a horizontal cart) [m/s]
};
/// The least-squares line through the observations of @p seen within @p window_s before
/// @p t_s (at most the newest up to t_s), evaluated at @p t_s.
ObjectEstimate estimateObject(const std::vector<sim::ObjectObservation>& seen, double t_s,
                              double window_s);

/// One replan (or the first plan) and what became of it.
struct ReplanRecord {
  double t_s = 0.0;       ///< observation time it planned from [s]
  double switch_s = 0.0;  ///< when it switches in (trajectory time) [s]
  double solve_ms = 0.0;  ///< wall time from the observation to the reference [ms]
  int iterations = 0;     ///< L-BFGS iterations (all calls)
  bool first = false;     ///< the plan at t = 0
  bool fallback = false;  ///< the warm start failed; the prior's guess was optimized
  /// "switched", "late" (solve beyond the deadline), "failed" (no guess passed).
  std::string result;
  /// The largest difference at the switch between the reference flown and the new one, of
  /// position [m], velocity [m/s] and acceleration [m/s^2] (platform and end effector).
  double jump_p = 0.0, jump_v = 0.0, jump_a = 0.0;
  Vec3 grasp_point_W = Vec3::Zero();  ///< the predicted grasp point it plans to [m]
  double grasp_time_s = 0.0;          ///< its grasp time (trajectory time) [s]
};

/// The receding-horizon planner of one flight. Not thread-safe (one per rollout).
class RecedingHorizon final : public sim::Replanner {
 public:
  /// @p pipeline, @p candidates: the moving task's pipeline and the deployed planner's
  /// initializations (DeployedPlanner::candidates; the first is the prior's nominal one);
  /// @p start_W, @p end_W: the flight's platform start and end; @p replan false: the first
  /// plan only (open loop). @p pipeline and @p candidates must outlive the planner.
  RecedingHorizon(const planner::Pipeline& pipeline,
                  const std::vector<planner::PriorInitializer>& candidates,
                  const DeploySettings& settings, const Vec3& start_W, const Vec3& end_W,
                  double reference_rate_hz, bool replan);

  std::optional<sim::Reference> update(double t_s,
                                       const std::vector<sim::ObjectObservation>& observations,
                                       const sim::Reference& flying) override;

  /// The reference to start the flight with: a hover at the start until the first plan.
  sim::Reference hover() const;
  /// Every plan made, in order.
  const std::vector<ReplanRecord>& records() const { return records_; }
  /// The plan flown now: its condition, z and switch time (none before the first plan).
  bool planned() const { return current_.has_value(); }
  const scene::Condition& condition() const { return current_->condition; }
  const VecX& z() const { return current_->z; }
  double switchTime() const { return current_->switch_s; }

 private:
  struct Plan {
    scene::Condition condition;
    VecX z;
    double switch_s = 0.0;
    traj::MincoS3 minco;
  };
  /// The condition of a plan that starts at @p switch_s (in @p motion, none: at rest at the
  /// start) to the grasp of an object estimated as @p object at @p t_s.
  scene::Condition conditionAt(double t_s, double switch_s, const ObjectEstimate& object,
                               const Vec3& start_W,
                               const std::optional<scene::Condition::Motion>& motion) const;
  /// The prior's guess of @p c (the prior sees the object at the scene's pose: the start and
  /// end moved by the object's shift, the guess's platform waypoints moved back).
  planner::InitResult priorGuess(const planner::PriorInitializer& prior,
                                 const scene::Condition& c) const;
  /// The previous plan shifted to start at @p switch_s, its grasp waypoint moved to the newly
  /// predicted grasp point of @p c.
  VecX shiftedGuess(double switch_s, const scene::Condition& c) const;
  std::optional<sim::Reference> firstPlan(double t_s, const ObjectEstimate& object,
                                          const sim::Reference& flying);
  std::optional<sim::Reference> replan(double t_s, const ObjectEstimate& object,
                                       const sim::Reference& flying);
  /// @p plan switched in at @p switch_s into @p flying; its jumps into @p record.
  sim::Reference splice(const sim::Reference& flying, const Plan& plan, ReplanRecord* record) const;

  const planner::Pipeline& pipeline_;
  const std::vector<planner::PriorInitializer>& candidates_;
  opt::ProblemModel replan_model_;  // the pipeline's, with the replan iteration limit
  opt::Workspace workspace_;
  DeploySettings settings_;
  Vec3 start_W_, end_W_;
  double rate_hz_;
  bool replan_;
  double window_s_;
  std::optional<Plan> current_;
  double next_replan_s_ = 0.0;
  std::vector<ReplanRecord> records_;
};

/// One flight of the moving task and what it planned.
struct MovingFlight {
  std::uint64_t seed = 0;  ///< the simulator's seed it flew with
  sim::Outcome outcome;
  std::optional<sim::MotionChange> change;  ///< the cart's change (none: constant)
  std::vector<ReplanRecord> records;        ///< every plan, the first included
  std::vector<sim::ObjectObservation> observations;
  /// Each reference switched in, with the time it was handed over.
  std::vector<std::pair<double, sim::Reference>> references;
};

/// Condition @p index of @p seed of @p pipeline's moving scene with the object's speed set to
/// @p speed_m_s along the drawn heading (the evaluation's cells share start, end and heading).
scene::Condition movingCondition(const planner::Pipeline& pipeline, std::uint64_t seed,
                                 std::uint64_t index, double speed_m_s);

/// Flies @p condition (its task entries: the object's velocity at t = 0) of @p session's moving
/// scene with the randomization of @p seed: the robot hovers at the start, the first plan is made
/// from the observations at t = 0 and, with @p replan, replanned at the deploy settings' rate;
/// with @p change the cart changes once (sim::MotionChange::draw of @p seed). @p options' log
/// and observer are used; its replanner, change and outputs are this function's. The one
/// moving flight of the CLI, the evaluation, Python and the demo.
MovingFlight flyMoving(const Session& session, const scene::Condition& condition,
                       std::uint64_t seed, bool change, bool replan, sim::RunOptions options = {});

/// The document of a moving flight ("format": "talon-moving"): the condition, the sampler's
/// @p seed and the flight's simulator seed, method,
/// the cart's change, the outcome and every plan (times, latency, iterations, result, the jumps
/// at its switch, its predicted grasp point and time). `talon moving` writes it, Python returns
/// it.
nlohmann::ordered_json movingJson(const MovingFlight& flight, const scene::Condition& condition,
                                  std::uint64_t seed, bool replan);

}  // namespace talon::deploy
