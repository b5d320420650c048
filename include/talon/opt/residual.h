/// @file
/// Residual terms: each requirement of the planning problem written once, and evaluated by the
/// optimizer and by the inspection alike (the cost model of Crocoddyl: a list of residuals, each
/// with its value and derivative).
///
/// A term owns one requirement's geometry and limits. The optimizer asks it for its penalty: a
/// weighted C^2 hinge of the violation with the planner's safety margin, and its gradient. The
/// inspection (inspection.h) asks the same term for its physical measure on a fine re-sampling:
/// a ratio to the limit or a clearance without the margin, which it folds into a named check.
/// Two kinds:
///  - SampledTerm: a constraint along the trajectory, evaluated at every sample
///    (`eq:sampled_penalty_evaluation`): speed, thrust, tilt, body rate, the delta arm, the
///    servos, collisions, the end effector against the tables and the object, the ground;
///  - GraspTerm: a requirement at the grasp time t_g: end-effector position
///    (`eq:grasp_position_penalty`), velocity (`eq:grasp_velocity_penalty`) and thrust direction
///    (`eq:grasp_orientation_penalty`).
/// The default terms are registered in terms.h; ProblemModel::withTerm adds one more.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/end_effector.h"
#include "talon/robot/flatness.h"
#include "talon/scene/scene.h"

namespace talon::opt {

/// The categories of the objective's per-term breakdown (what `terms` reports).
enum class Term {
  kEnergy,
  kTime,
  kSpeed,
  kThrust,
  kTilt,
  kBodyRate,
  kArmFeasibility,
  kServoRate,
  kPlatformCollision,
  kArmCollision,
  kGround,
  kEePenetration,
  kGraspPosition,
  kGraspVelocity,
  kGraspOrientation,
  kGraspLearned,     ///< lambda_EAC E_EAC (a learned grasp cost replacing the three above)
  kSupport,          ///< lambda_support J_support of the learned grasp cost
  kGatePosition,     ///< the platform at the gate's centre at the crossing time (task gate)
  kGateOrientation,  ///< the thrust axis along the gate's short axis at the crossing (task gate)
  kGateClearance,    ///< the platform, arm and gripper clear of the gate's bars (task gate)
  kThrowLanding,     ///< the ball's ballistic landing at the basket's aim (task throw)
  kThrowEntry,       ///< the ball's descent at least entry_angle_min_deg steep (task throw)
  kBasketClearance,  ///< the platform, arm and gripper clear of the basket (task throw)
  kCount
};
/// Number of categories.
constexpr int kNumTerms = static_cast<int>(Term::kCount);
/// Number of categories of the prescribed objective (`eq:aerial_grasping_problem`), energy
/// through grasp orientation.
constexpr int kNumPrescribedTerms = static_cast<int>(Term::kGraspLearned);
/// Per-category values (weighted, as they enter J).
using TermValues = std::array<double, kNumTerms>;
/// Snake-case name of a category ("energy", "grasp_position", ...).
const char* termName(Term term);

/// The C^2 smoothed hinge: 0 for x <= 0, x^3/mu^2 - x^4/(2 mu^3) on (0, mu), x - mu/2 beyond;
/// its slope goes to @p slope.
double smoothHinge(double x, double mu, double* slope);

/// Thresholds of the inspection's verdict "usable".
struct UsableCriteria {
  double position_m = 0.01;           ///< end-effector position error at t_g [m]
  double velocity_m_s = 0.1;          ///< end-effector velocity error at t_g [m/s]
  double thrust_direction_deg = 5.0;  ///< thrust-direction error at t_g [deg]
  double limit_tolerance = 0.02;      ///< every limit may be exceeded by this fraction
  /// After t_g the carried object's bottom may dip this far below the table top while the
  /// grasp's downward velocity reverses (the pads slide down the box; it rests on the table) [m].
  double carried_tolerance_m = 0.01;
};

/// How an inspection check folds its measure over the samples, and when it fails.
enum class CheckKind {
  kRatio,      ///< max of value / limit; fails above 1 + limit_tolerance (enters worst_limit_ratio)
  kExcess,     ///< max of an excess beyond a limit (<= 0 inside); fails above limit_tolerance
  kClearance,  ///< min of a clearance beyond contact [m]; fails below 0
  kHolds,      ///< min of 1 (holds) or 0 (violated); fails below 1
  kError,      ///< the error at t_g; fails above CheckSpec::threshold
};

/// One named check of the inspection.
struct CheckSpec {
  std::string key;  ///< name in the report and the trajectory file ("speed_ratio")
  CheckKind kind = CheckKind::kRatio;
  int rank = 0;            ///< verdict order: the failing check of lowest rank names the failure
  std::string failure;     ///< the failure text; "{}" (fmt) is replaced by the value
  double threshold = 0.0;  ///< kError only: the largest value that passes
};

/// The whole-body state at one sample time, with what several terms share computed once.
struct SampleState {
  const scene::Condition* condition = nullptr;  ///< the plan's condition (the task's entries)
  double t_s = 0.0;                             ///< trajectory time (from the start) [s]
  bool carrying = false;  ///< the gripper holds the object (grasp: after t_g; place: before)
  Vec3 p_b = Vec3::Zero(), v_b = Vec3::Zero();  ///< platform position [m] and velocity [m/s]
  Vec3 a_b = Vec3::Zero(), j_b = Vec3::Zero();  ///< acceleration [m/s^2] and jerk [m/s^3]
  Vec3 p_D = Vec3::Zero(), v_D = Vec3::Zero();  ///< end effector in F_D [m], [m/s]
  robot::FlatState flat;                        ///< thrust, attitude and body rates of (a_b, j_b)
  robot::ArmSample arm;                         ///< delta IK, joint rates and margins of (p_D, v_D)
  /// The arm midpoint and the end effector relative to the platform, body frame [m].
  Vec3 r_mid_B = Vec3::Zero(), r_ee_B = Vec3::Zero();
  /// The same in the world frame [m].
  Vec3 p_mid_W = Vec3::Zero(), p_ee_W = Vec3::Zero();
};

/// Where a sampled term puts its weighted gradient: direct parts, the world points (the
/// evaluation chains them through the attitude once per sample) and the flatness outputs.
struct SampleGradient {
  Vec3 p_b = Vec3::Zero(), v_b = Vec3::Zero(), a_b = Vec3::Zero(), j_b = Vec3::Zero();
  Vec3 p_D = Vec3::Zero(), v_D = Vec3::Zero();
  Vec3 mid_W = Vec3::Zero();  ///< d / d p_mid_W
  Vec3 ee_W = Vec3::Zero();   ///< d / d p_ee_W
  robot::FlatGradient flat;   ///< d / d flatness outputs
  double t = 0.0;             ///< d / d trajectory time (a moving object's terms)
  bool active = false;        ///< a direct part was added
  bool flat_active = false;   ///< flat was added to
};

/// The penalty of one sample: adds weight * lambda * hinge(violation) to the sample's cost and
/// to its category, and returns the derivative with respect to the violation (0 when inactive).
class Penalty {
 public:
  /// @p weight: the sample's trapezoidal weight [s]; @p mu: the hinge smoothing.
  Penalty(double weight, double mu, TermValues* terms) : weight_(weight), mu_(mu), terms_(terms) {}
  double operator()(Term term, double lambda, double violation);
  /// The cost added so far.
  double cost() const { return cost_; }

 private:
  double weight_, mu_;
  TermValues* terms_;
  double cost_ = 0.0;
};

/// A requirement along the trajectory. Immutable and thread-safe.
class SampledTerm {
 public:
  virtual ~SampledTerm() = default;
  /// The breakdown category of its penalty.
  virtual Term category() const = 0;
  /// Its inspection checks (one measure slot each, in this order).
  virtual std::vector<CheckSpec> checks(const UsableCriteria& criteria) const = 0;
  /// The optimizer: adds its penalty at @p s through @p penalty and its gradient into @p g.
  virtual void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const = 0;
  /// The inspection: folds its measures at @p s into @p values (one per check; max for ratios
  /// and excesses, min for clearances and holds).
  virtual void measure(const SampleState& s, const UsableCriteria& criteria,
                       double* values) const = 0;
};

/// The whole-body state at the grasp time t_g.
struct GraspState {
  const scene::Condition* condition = nullptr;  ///< the plan's condition (the task's entries)
  double grasp_time_s = 0.0;                    ///< grasp time [s]
  Vec3 p_b = Vec3::Zero();                      ///< platform position [m]
  Vec3 v_b = Vec3::Zero();                      ///< platform velocity [m/s]
  Vec3 a_b = Vec3::Zero();                      ///< platform acceleration [m/s^2]
  Vec3 j_b = Vec3::Zero();                      ///< platform jerk [m/s^3]
  Vec3 p_D = Vec3::Zero();                      ///< end effector in F_D [m]
  Vec3 v_D = Vec3::Zero();                      ///< end-effector velocity in F_D [m/s]
  robot::FlatState flat;                        ///< flatness outputs
  robot::EndEffectorState ee;                   ///< world end-effector state
};

/// Where a grasp term puts its weighted gradient.
struct GraspGradient {
  Vec3 p_e_W = Vec3::Zero();  ///< d / d world end-effector position at t_g
  Vec3 v_e_W = Vec3::Zero();  ///< d / d world end-effector velocity at t_g
  Vec3 a_b = Vec3::Zero();    ///< d / d platform acceleration, direct part
  Vec3 p_b = Vec3::Zero();    ///< d / d platform position, direct part
  double t_g = 0.0;           ///< d / d grasp time, direct part (a moving target)
};

/// A requirement at the grasp time. Immutable and thread-safe.
class GraspTerm {
 public:
  virtual ~GraspTerm() = default;
  /// The breakdown category of its penalty.
  virtual Term category() const = 0;
  /// The progressive objective J^(level) (`eq:progressive_objectives`) from which on it is
  /// penalized (the inspection checks it at every level).
  virtual int level() const = 0;
  /// Its inspection check.
  virtual CheckSpec check(const UsableCriteria& criteria) const = 0;
  /// The optimizer: its weighted value at @p g, its gradient added into @p grad.
  virtual double penalize(const GraspState& g, GraspGradient* grad) const = 0;
  /// The inspection: its error at @p g.
  virtual double measure(const GraspState& g) const = 0;
};

}  // namespace talon::opt
