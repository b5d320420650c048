/// @file
/// The whole-body aerial grasping problem (`eq:aerial_grasping_problem`):
/// \f[ J = w_E \int \|p^{(3)}\|^2 dt + \rho T_\Sigma + \sum_k \lambda_k P_k
///       + \lambda_e J_{pe} + \lambda_v J_{ve} + \lambda_o J_{oe} \f]
/// over x = [w_1 .. w_{M-1}, tau_1 .. tau_M] with T_i = T(tau_i) (the duration map). The
/// trajectory is p(t) = [p_b(t); ^D p_e(t)] (MINCO, s = 3), at rest at both ends with the end
/// effector at home. Each sampled penalty P_k integrates a C^2 hinge of a constraint violation
/// over N samples per piece with trapezoidal weights (`eq:sampled_penalty_evaluation`); the
/// grasp terms are evaluated at t_g, the end of the grasp waypoint's piece. Every term has an
/// analytic gradient that reaches the waypoints and durations through the MINCO adjoint.
///
/// The model/data split of MuJoCo and Crocoddyl: a ProblemModel is immutable and shared by
/// threads (robot, scene, settings and the residual terms of residual.h / terms.h); a Workspace
/// holds one thread's buffers; the condition (the plan's endpoints) is an argument of every
/// call.
#pragma once

#include <memory>
#include <string>

#include "talon/core/types.h"
#include "talon/opt/residual.h"
#include "talon/opt/settings.h"
#include "talon/opt/terms.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/end_effector.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/traj/duration_map.h"
#include "talon/traj/minco.h"
#include "talon/traj/samples.h"

namespace talon::opt {

class ProblemModel;

/// A grasping cost that replaces the prescribed position, velocity and orientation terms in the
/// objective (`eq:eac_grasping_cost`; the critic module provides the learned one). It sees the
/// trajectory the objective has built and adds its gradient at the level of the MINCO
/// coefficients and durations (so one adjoint solve serves every term) plus any direct
/// dependence on z.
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
  /// Cost of the trajectory of @p z for @p condition, already built into @p minco.
  /// Thread-safe.
  virtual Value evaluate(const scene::Condition& condition, const traj::MincoS3& minco,
                         const VecX& z, const Gradient* gradient) const = 0;
};

/// A plan's platform start and end in the world frame [m].
struct Endpoints {
  Vec3 start_W = Vec3::Zero();
  Vec3 end_W = Vec3::Zero();
};

/// One thread's buffers for evaluating a ProblemModel (the MINCO system and the gradient
/// accumulators). Not thread-safe; reuse one per thread: evaluations do not allocate.
class Workspace {
 public:
  explicit Workspace(const ProblemModel& model);
  /// The per-category breakdown of the last evaluation.
  const TermValues& terms() const { return terms_; }

 private:
  friend class ProblemModel;
  traj::MincoS3 minco_;
  bool ready_ = false;
  Mat6X waypoints_;
  VecX durations_;
  MatX6 grad_c_;
  VecX grad_T_;
  Mat6X grad_q_;
  VecX grad_dur_;
  TermValues terms_{};
};

/// The immutable problem: robot, scene, settings and the residual terms. Copyable (its terms
/// are shared); every method is const and thread-safe.
class ProblemModel {
 public:
  /// The prescribed objective J^(objective_level) with the default terms (terms.h).
  ProblemModel(const robot::RobotParams& robot, const scene::Scene& scene,
               const OptimizerSettings& settings);

  /// This model with @p cost in place of the prescribed grasp terms in the objective (the
  /// inspection still checks them); nullptr restores them.
  ProblemModel withGraspCost(std::shared_ptr<const GraspCost> cost) const;
  /// This model with one more sampled term (penalized after the others, checked by the
  /// inspection under its own names).
  ProblemModel withTerm(std::shared_ptr<const SampledTerm> term) const;
  /// This model with another optimizer iteration limit (lbfgs.max_iterations, >= 1).
  ProblemModel withIterationLimit(int max_iterations) const;

  /// J(x) for @p condition; @p grad (may be null) receives dJ/dx; the breakdown goes to
  /// ws.terms(). Non-finite inputs give +inf.
  double evaluate(const scene::Condition& condition, const VecX& x, VecX* grad,
                  Workspace& ws) const;

  /// Number of optimization variables, 6 (M - 1) + M.
  int numVariables() const { return settings_.layout().size(); }
  /// The layout of z.
  traj::ZLayout layout() const { return settings_.layout(); }
  /// x (waypoints, tau) from z (waypoints, durations [s]).
  VecX variablesFromZ(const VecX& z) const;
  /// z from x.
  VecX zFromVariables(const VecX& x) const;

  /// The world endpoints of @p condition.
  Endpoints endpoints(const scene::Condition& condition) const;
  /// Builds the trajectory of (@p condition, @p z) into @p minco.
  void buildTrajectory(const scene::Condition& condition, const VecX& z,
                       traj::MincoS3* minco) const;
  /// The trajectory of (@p condition, @p z) sampled at @p rate_hz (what the simulator flies and
  /// the trajectory file stores).
  traj::SampledTrajectory sampleTrajectory(const scene::Condition& condition, const VecX& z,
                                           double rate_hz) const;
  /// The world end-effector position of every sample of @p samples.
  std::vector<Vec3> endEffectorPositions(const traj::SampledTrajectory& samples) const;
  /// The whole-body state at the grasp time of a trajectory built for @p condition (kept by
  /// pointer in the state: it must outlive it).
  GraspState graspState(const traj::MincoS3& minco, const scene::Condition& condition) const;
  /// The whole-body state at one time of a trajectory for @p condition (kept by pointer), with
  /// what the terms share; @p after_key_time: the sample is after t_g (whether the gripper
  /// carries the object then is the task's, scene::Scene::carriedBeforeKeyTime).
  SampleState sampleState(const Vec6& p, const Vec6& v, const Vec6& a, const Vec6& j, double t_s,
                          bool after_key_time, const scene::Condition& condition) const;
  /// Grasp time t_g = T_1 + ... + T_g of z [s].
  double graspTime(const VecX& z) const { return settings_.layout().graspTime(z); }

  const robot::RobotParams& robot() const { return robot_; }
  const scene::Scene& scene() const { return scene_; }
  const OptimizerSettings& settings() const { return settings_; }
  const robot::DeltaArm& delta() const { return delta_; }
  const robot::EndEffectorKinematics& endEffector() const { return ee_; }
  /// Desired grasp point [m] (the task's key point, scene::Scene::keyPoint: the gate's centre
  /// for the gate).
  const Vec3& graspPoint() const { return grasp_point_W_; }
  /// The learned grasping cost (nullptr: the prescribed terms).
  const GraspCost* graspCost() const { return grasp_cost_.get(); }
  /// The sampled terms, in evaluation order.
  const SampledTerms& sampledTerms() const { return sampled_; }
  /// The grasp terms, in evaluation order.
  const GraspTerms& graspTerms() const { return grasp_; }

 private:
  /// The MINCO boundary of @p condition: the start at rest with the end effector at home, or in
  /// the condition's start motion; the end at rest with the end effector at home.
  void boundary(const scene::Condition& condition, Mat63* head, Mat63* tail) const;
  /// Resets @p ws's MINCO boundary for @p condition when it is not prepared for it.
  void prepare(const scene::Condition& condition, Workspace& ws) const;

  robot::RobotParams robot_;
  scene::Scene scene_;
  OptimizerSettings settings_;
  robot::DeltaArm delta_;
  robot::EndEffectorKinematics ee_;
  traj::DurationMap duration_map_;
  Vec3 grasp_point_W_ = Vec3::Zero();
  SampledTerms sampled_;
  GraspTerms grasp_;
  std::shared_ptr<const GraspCost> grasp_cost_;
};

}  // namespace talon::opt
