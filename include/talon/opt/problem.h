/// @file
/// The whole-body aerial grasping problem (`eq:aerial_grasping_problem`):
/// \f[ J = w_E \int \|p^{(3)}\|^2 dt + \rho T_\Sigma + \sum_k \lambda_k P_k
///       + \lambda_e J_{pe} + \lambda_v J_{ve} + \lambda_o J_{oe} \f]
/// over x = [w_1 .. w_{M-1}, tau_1 .. tau_M] with T_i = T(tau_i) (the duration map). The
/// trajectory is p(t) = [p_b(t); ^D p_e(t)] (MINCO, s = 3), at rest at both ends with the end
/// effector at home. Each sampled penalty P_k integrates a C^2 hinge of a constraint
/// violation over N samples per piece with trapezoidal weights (`eq:sampled_penalty_evaluation`);
/// the grasp terms are evaluated at t_g, the end of the grasp waypoint's piece. Every term has
/// an analytic gradient that reaches the waypoints and durations through the MINCO adjoint.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "talon/core/types.h"
#include "talon/opt/settings.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/end_effector.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/traj/duration_map.h"
#include "talon/traj/minco.h"

namespace talon::opt {

/// The terms of the objective, for the per-term breakdown.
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
  kGraspLearned,  ///< lambda_EAC E_EAC (a learned grasp cost replacing the three above)
  kSupport,       ///< lambda_support J_support of the learned grasp cost
  kCount
};
/// Number of terms.
constexpr int kNumTerms = static_cast<int>(Term::kCount);
/// Number of terms of the prescribed objective (`eq:aerial_grasping_problem`), energy through
/// grasp orientation.
constexpr int kNumPrescribedTerms = static_cast<int>(Term::kGraspLearned);
/// Per-term values (weighted, as they enter J).
using TermValues = std::array<double, kNumTerms>;
/// Snake-case name of a term ("energy", "grasp_position", ...).
const char* termName(Term term);

/// The C^2 smoothed hinge: 0 for x <= 0, x^3/mu^2 - x^4/(2 mu^3) on (0, mu), x - mu/2 beyond.
double smoothHinge(double x, double mu, double* slope);

/// State of the whole body at the grasp time.
struct GraspState {
  double t_g_s = 0.0;          ///< grasp time [s]
  Vec3 p_b = Vec3::Zero();     ///< platform position [m]
  Vec3 v_b = Vec3::Zero();     ///< platform velocity [m/s]
  Vec3 a_b = Vec3::Zero();     ///< platform acceleration [m/s^2]
  Vec3 j_b = Vec3::Zero();     ///< platform jerk [m/s^3]
  Vec3 p_D = Vec3::Zero();     ///< end effector in F_D [m]
  Vec3 v_D = Vec3::Zero();     ///< end-effector velocity in F_D [m/s]
  robot::FlatState flat;       ///< flatness outputs
  robot::EndEffectorState ee;  ///< world end-effector state
};

class WholeBodyProblem;

/// A grasping cost that replaces the prescribed position, velocity and orientation terms
/// (`eq:eac_grasping_cost`; the critic module provides the learned one). It sees the trajectory
/// the problem has built and adds its gradient at the level of the MINCO coefficients and
/// durations (so one adjoint solve serves every term) plus any direct dependence on z.
class GraspCost {
 public:
  virtual ~GraspCost() = default;
  /// Where the gradient goes; every pointer is set together or the struct is not passed.
  struct Gradient {
    MatX6* coefficients;  ///< d cost / d MINCO coefficients (added to)
    VecX* durations;      ///< d cost / d durations, explicit part (added to)
    VecX* z;              ///< d cost / d z, direct part (waypoints, durations; added to)
  };
  /// The two weighted parts of the cost, as they enter J.
  struct Value {
    double grasp = 0.0;    ///< Term::kGraspLearned
    double support = 0.0;  ///< Term::kSupport
  };
  /// Cost of the trajectory of @p z, already built into @p minco by @p problem. Thread-safe
  /// (the problem is per thread, the cost may be shared).
  virtual Value evaluate(const WholeBodyProblem& problem, const traj::MincoS3& minco, const VecX& z,
                         const Gradient* gradient) const = 0;
};

/// The problem for one scene and one pair of endpoints. Holds a MINCO workspace: evaluate() is
/// not thread-safe, use one problem per thread.
class WholeBodyProblem {
 public:
  WholeBodyProblem(const robot::RobotParams& robot, const scene::Scene& scene,
                   const OptimizerSettings& settings);

  /// Sets the start and end platform positions (world frame) [m].
  void setEndpoints(const Vec3& start_W, const Vec3& end_W);
  /// Sets the endpoints from a condition in the scene's local frame.
  void setCondition(const scene::Condition& condition);

  /// Number of optimization variables, 6 (M - 1) + M.
  int numVariables() const { return settings_.layout().size(); }
  /// J(x); @p grad (may be null) receives dJ/dx. Non-finite inputs give +inf.
  double evaluate(const VecX& x, VecX* grad);
  /// Per-term values of the last evaluate().
  const TermValues& terms() const { return terms_; }
  /// Replaces the prescribed grasp terms by @p cost (nullptr restores them).
  void setGraspCost(std::shared_ptr<const GraspCost> cost) { grasp_cost_ = std::move(cost); }
  /// The installed grasp cost (nullptr: the prescribed terms).
  const GraspCost* graspCost() const { return grasp_cost_.get(); }

  /// x (waypoints, tau) from z (waypoints, durations [s]).
  VecX variablesFromZ(const VecX& z) const;
  /// z from x.
  VecX zFromVariables(const VecX& x) const;
  /// Builds the trajectory of z (waypoints, durations) into @p minco.
  void buildTrajectory(const VecX& z, traj::MincoS3* minco) const;
  /// The whole-body state at the grasp time of a built trajectory.
  GraspState graspState(const traj::MincoS3& minco) const;
  /// Grasp time of z [s].
  double graspTime(const VecX& z) const;

  const robot::RobotParams& robot() const { return robot_; }
  const scene::Scene& scene() const { return scene_; }
  const OptimizerSettings& settings() const { return settings_; }
  const robot::DeltaArm& delta() const { return delta_; }
  const robot::EndEffectorKinematics& endEffector() const { return ee_; }
  const Vec3& start() const { return start_W_; }
  const Vec3& end() const { return end_W_; }
  /// Desired grasp point [m].
  const Vec3& graspPoint() const { return grasp_point_W_; }

 private:
  struct SampleGrad {
    Vec3 p_b, v_b, a_b, j_b, p_D, v_D;
  };
  /// Weighted penalty cost of one sample; adds weighted gradients into @p g. Returns true if
  /// any penalty was active.
  bool samplePenalty(const Vec6& p, const Vec6& v, const Vec6& a, const Vec6& j, double weight,
                     bool carrying, double* cost, SampleGrad* g);
  /// Adds a hinge penalty; returns its slope (0 if inactive).
  double penalize(Term term, double lambda, double violation, double weight, double* cost);

  robot::RobotParams robot_;
  scene::Scene scene_;
  OptimizerSettings settings_;
  robot::DeltaArm delta_;
  robot::EndEffectorKinematics ee_;
  traj::DurationMap duration_map_;
  Vec3 start_W_ = Vec3::Zero();
  Vec3 end_W_ = Vec3::Zero();
  Vec3 grasp_point_W_ = Vec3::Zero();
  std::vector<scene::Primitive> obstacles_;  // tables and obstacles
  scene::Primitive object_;
  /// Clearance the grasp point keeps from table tops while it carries the object (after t_g):
  /// the object's bottom, its height minus the grasp depth below its top [m].
  double carried_clearance_m_ = 0.0;
  double cos_tilt_max_;

  // Workspace.
  traj::MincoS3 minco_;
  Mat6X waypoints_;
  VecX durations_;
  MatX6 grad_c_;
  VecX grad_T_;
  Mat6X grad_q_;
  VecX grad_dur_;
  TermValues terms_{};
  std::shared_ptr<const GraspCost> grasp_cost_;
};

}  // namespace talon::opt
