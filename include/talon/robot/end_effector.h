/// @file
/// World-frame end-effector kinematics of the aerial manipulator (`eq:ee_world_position` and
/// its time derivative, `eq:grasp_velocity_decomposition`):
/// \f[ p_e = R_B r + p_b,\qquad r = {}^B p_D + {}^D p_e, \f]
/// \f[ v_e = v_b + R_B\,{}^D\dot p_e + R_B (\omega_B \times r) = v_b + v_{arm} + v_{rot}, \f]
/// with R_B and omega_B from the flatness map (F_B and F_D differ only by a translation).
#pragma once

#include "talon/core/types.h"
#include "talon/robot/flatness.h"
#include "talon/robot/robot_params.h"

namespace talon::robot {

/// End-effector position and velocity in the world frame, with the velocity decomposition.
struct EndEffectorState {
  Vec3 p_W = Vec3::Zero();      ///< end-effector position p_e [m]
  Vec3 v_W = Vec3::Zero();      ///< end-effector velocity v_e [m/s]
  Vec3 v_arm_W = Vec3::Zero();  ///< part induced by the arm's relative motion [m/s]
  Vec3 v_rot_W = Vec3::Zero();  ///< part induced by the platform's rotation [m/s]
  Vec3 r_B = Vec3::Zero();      ///< lever arm ^B p_D + ^D p_e [m]
};

/// Gradients of a scalar loss with respect to the platform and arm states.
struct EndEffectorGradient {
  Vec3 p_b = Vec3::Zero();  ///< dL / dp_b
  Vec3 v_b = Vec3::Zero();  ///< dL / dv_b
  Vec3 a_b = Vec3::Zero();  ///< dL / da_b (through R_B and omega_B)
  Vec3 j_b = Vec3::Zero();  ///< dL / dj_b (through omega_B)
  Vec3 p_D = Vec3::Zero();  ///< dL / d ^D p_e
  Vec3 v_D = Vec3::Zero();  ///< dL / d ^D pdot_e
};

/// World-frame end-effector kinematics; immutable, allocation-free.
class EndEffectorKinematics {
 public:
  explicit EndEffectorKinematics(const RobotParams& params);

  /// Position and velocity from the platform state (p_b, v_b [world]), the arm state
  /// (^D p_e, ^D pdot_e) and the flatness outputs of (a_b, j_b).
  EndEffectorState forward(const Vec3& p_b, const Vec3& v_b, const Vec3& p_D, const Vec3& v_D,
                           const FlatState& flat) const;

  /// Reverse mode from dL/dp_e and dL/dv_e. Writes the direct gradients into @p grad (p_b,
  /// v_b, p_D, v_D; a_b and j_b untouched) and accumulates dL/dR_B and dL/domega_B into
  /// @p grad_flat for the flatness backward pass.
  void backwardPartial(const FlatState& flat, const EndEffectorState& state, const Vec3& grad_p,
                       const Vec3& grad_v, const Vec3& v_D, EndEffectorGradient* grad,
                       FlatGradient* grad_flat) const;

  /// Convenience: the full forward pass from (p_b, v_b, a_b, j_b, ^D p_e, ^D pdot_e).
  EndEffectorState evaluate(const Vec3& p_b, const Vec3& v_b, const Vec3& a_b, const Vec3& j_b,
                            const Vec3& p_D, const Vec3& v_D) const;
  /// Convenience: the full gradient of L(p_e, v_e) with respect to all six inputs.
  EndEffectorGradient gradient(const Vec3& p_b, const Vec3& v_b, const Vec3& a_b, const Vec3& j_b,
                               const Vec3& p_D, const Vec3& v_D, const Vec3& grad_p,
                               const Vec3& grad_v) const;

  /// The flatness map it uses (mass and gravity of the robot).
  const FlatnessMap& flatness() const { return flatness_; }

 private:
  FlatnessMap flatness_;
  Vec3 p_B_D_;
};

}  // namespace talon::robot
