/// @file
/// Closed-form kinematics of the rotary delta arm.
///
/// Arm i (i = 0, 1, 2) has its shoulder at B_i = R_b u_i with u_i = (cos phi_i, sin phi_i, 0),
/// phi_i = 120 deg * i, in the delta frame F_D (z up, end effector below). With joint angle
/// theta_i (0 = upper arm horizontal pointing outward, positive = downward) the elbow is
/// \f[ E_i = B_i + L_a (\cos\theta_i u_i - \sin\theta_i e_3), \f]
/// and the forearm closes the chain at P_i = p + r_e u_i: \f$ \|P_i - E_i\| = L_f \f$.
///
/// In arm i's plane, with x = (p - (R_b - r_e) u_i) . u_i, y the tangential and z the vertical
/// coordinate, the closure reads \f$ 2 L_a (x\cos\theta - z\sin\theta) = K \f$ with
/// \f$ K = x^2 + y^2 + z^2 + L_a^2 - L_f^2 \f$. It has a solution iff the discriminant
/// \f$ \Delta = 4 L_a^2 (x^2 + z^2) - K^2 \ge 0 \f$; the elbow-out branch is
/// \f$ \theta = 2\arctan\big((K - 2 L_a x) / (\sqrt{\Delta} - 2 L_a z)\big) \f$.
///
/// p is the end plate's centre. The arm's end-effector point, the one every function here
/// takes and returns as p_D, is the grasp point between the finger pads, p_D = p + t with
/// t = (0, 0, tool_z_m) (the plate stays parallel to the base, so t is constant in F_D).
#pragma once

#include <string>

#include "talon/core/types.h"
#include "talon/robot/robot_params.h"

namespace talon::robot {

/// Result of delta inverse kinematics.
struct DeltaIkResult {
  Vec3 joints_rad = Vec3::Zero();  ///< theta_0..2 [rad]; meaningful only if reachable
  bool reachable = false;          ///< every arm's discriminant is >= 0
  bool within_limits = false;      ///< every joint within [joint_min, joint_max]
  /// Reachable and within the joint limits.
  bool feasible() const { return reachable && within_limits; }
};

/// Result of delta forward kinematics.
struct DeltaFkResult {
  Vec3 p_D_m = Vec3::Zero();   ///< end-effector position in F_D [m]; meaningful only if reachable
  bool reachable = false;      ///< the three forearm spheres intersect
  bool within_limits = false;  ///< the given joints are within the limits
  /// Reachable and within the joint limits.
  bool feasible() const { return reachable && within_limits; }
};

/// Constraint margins of a point: 3 discriminant margins (dimensionless, c_i^2 - 1 with
/// c_i = K_i / (2 L_a rho_i)), then 3 lower-limit margins (joint_min - theta_i [rad]), then 3
/// upper-limit margins (theta_i - joint_max [rad]). Negative = satisfied.
using DeltaMargins = Eigen::Matrix<double, 9, 1>;
/// Jacobian of DeltaMargins with respect to the point in F_D (9 x 3).
using DeltaMarginJacobian = Eigen::Matrix<double, 9, 3>;

/// Everything the optimizer needs about the arm at one sample (point and velocity), computed in
/// one pass with a single IK (cos and sin of the joints from the half-angle tangent, no extra
/// trigonometry). Gradients are formed on demand from the cached quantities. For an arm that
/// cannot reach the point (negative discriminant) the joint angle is undefined: its joint-limit
/// margins are set to -1 and its rate to 0, so that only its discriminant margin acts.
struct ArmSample {
  Vec3 joints_rad = Vec3::Zero();   ///< IK joint angles [rad] (discriminant clamped at 0)
  Vec3 rates_rad_s = Vec3::Zero();  ///< joint rates J v [rad/s]
  DeltaMargins margins = DeltaMargins::Zero();  ///< as DeltaArm::margins()
  bool reachable = false;                       ///< every discriminant >= 0
  // Cached per arm: forearm vector f = P - E, dE/dtheta, d2E/dtheta2, f . dE/dtheta.
  Vec3 forearm[3];
  Vec3 elbow_rate[3];
  Vec3 elbow_accel[3];
  double denom[3] = {1.0, 1.0, 1.0};
  Vec3 p_D = Vec3::Zero();
  Vec3 v_D = Vec3::Zero();
};

/// The delta arm's kinematics. Immutable after construction; all methods are const and
/// allocation-free.
class DeltaArm {
 public:
  explicit DeltaArm(const DeltaArmParams& params);

  /// Inverse kinematics of an end-effector position ^D p_e [m]. When an arm cannot reach, its
  /// angle is computed with the discriminant clamped to zero and `reachable` is false.
  DeltaIkResult inverse(const Vec3& p_D) const;

  /// Forward kinematics of joint angles [rad]: the lower intersection of the three spheres.
  DeltaFkResult forward(const Vec3& joints_rad) const;

  /// Why the IK result @p ik of @p p_D is not feasible ("" when it is): the arm that cannot reach
  /// ("outside the workspace: arm i cannot reach") or "joint limit exceeded".
  std::string ikProblem(const Vec3& p_D, const DeltaIkResult& ik) const;
  /// Why the FK result @p fk is not feasible ("" when it is).
  static std::string fkProblem(const DeltaFkResult& fk);

  /// Joint-rate Jacobian d theta / d p (3 x 3, [rad/m]) at a point and its IK joint angles.
  Mat3 jointJacobian(const Vec3& p_D, const Vec3& joints_rad) const;

  /// Joint rates thetadot = J(p) v [rad/s] of an end-effector velocity @p v_D [m/s] at @p p_D
  /// with IK joints @p joints_rad; @p d_dp and @p d_dv (may be null) receive d thetadot / dp
  /// (which includes the change of J with p) and d thetadot / dv = J.
  Vec3 jointRates(const Vec3& p_D, const Vec3& v_D, const Vec3& joints_rad, Mat3* d_dp = nullptr,
                  Mat3* d_dv = nullptr) const;

  /// Constraint margins (see DeltaMargins) and, if @p jacobian is non-null, their Jacobian.
  /// For an arm that cannot reach the point, its joint-limit margins are -1 (see ArmSample).
  DeltaMargins margins(const Vec3& p_D, DeltaMarginJacobian* jacobian = nullptr) const;

  /// A smooth scalar feasibility margin: the log-sum-exp (sharpness @p sharpness) of the nine
  /// margins. It upper-bounds their maximum, so a negative value means every constraint holds
  /// with margin. @p gradient (d/dp, may be null) receives its gradient.
  double feasibilityMargin(const Vec3& p_D, Vec3* gradient = nullptr,
                           double sharpness = 50.0) const;

  /// IK, joint rates and margins of a point @p p_D with velocity @p v_D in one pass.
  void analyze(const Vec3& p_D, const Vec3& v_D, ArmSample* sample) const;
  /// d theta_i / dp (row i of the joint Jacobian) of an analyzed sample.
  Vec3 jointGradient(const ArmSample& sample, int arm) const {
    return sample.forearm[arm] / sample.denom[arm];
  }
  /// Gradient of margin @p k (see DeltaMargins) of an analyzed sample w.r.t. the point.
  Vec3 marginGradient(const ArmSample& sample, int k) const;
  /// Gradients of the rate of joint @p arm w.r.t. the point (@p d_dp) and velocity (@p d_dv).
  void rateGradient(const ArmSample& sample, int arm, Vec3* d_dp, Vec3* d_dv) const;

  /// Shoulder joint position B_i in F_D [m].
  Vec3 shoulder(int arm) const { return params_.base_radius_m * radial_[arm]; }
  /// Elbow position E_i in F_D for joint angle @p theta_rad [m].
  Vec3 elbow(int arm, double theta_rad) const;
  /// The end plate's centre for an end-effector (grasp) point @p p_D, both in F_D [m].
  Vec3 plate(const Vec3& p_D) const { return p_D - tool_; }
  /// The grasp point relative to the end plate, t = (0, 0, tool_z_m) in F_D [m].
  const Vec3& tool() const { return tool_; }
  /// Unit radial direction u_i of arm @p arm in F_D.
  const Vec3& radial(int arm) const { return radial_[arm]; }
  /// The parameters.
  const DeltaArmParams& params() const { return params_; }

 private:
  DeltaArmParams params_;
  Vec3 radial_[3];
  Vec3 tangential_[3];
  Vec3 tool_ = Vec3::Zero();
};

}  // namespace talon::robot
