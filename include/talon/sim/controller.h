/// @file
/// The flight controller of the simulated vehicle, as on a real one: a cascaded geometric
/// controller (position with integral -> desired thrust vector; attitude on SO(3) -> body-rate
/// command; body-rate loop -> torque), the X-quadrotor allocation matrix, the quadratic thrust
/// model f = k_f w^2 and a first-order motor lag with saturation.
#pragma once

#include <array>

#include "talon/core/types.h"
#include "talon/robot/flatness.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"

namespace talon::sim {

/// Measured rigid-body state of the platform.
struct PlatformState {
  Vec3 p_W = Vec3::Zero();       ///< position [m]
  Vec3 v_W = Vec3::Zero();       ///< velocity [m/s]
  Mat3 R_WB = Mat3::Identity();  ///< attitude
  Vec3 omega_B = Vec3::Zero();   ///< body rates [rad/s]
};

/// Platform reference at one instant (yaw 0).
struct PlatformReference {
  Vec3 p_W = Vec3::Zero();  ///< [m]
  Vec3 v_W = Vec3::Zero();  ///< [m/s]
  Vec3 a_W = Vec3::Zero();  ///< [m/s^2]
  Vec3 j_W = Vec3::Zero();  ///< [m/s^3]
};

/// Collective thrust and body torque command.
struct WrenchCommand {
  double thrust_n = 0.0;         ///< along z_B [N]
  Vec3 torque_B = Vec3::Zero();  ///< [N m]
};

/// The cascaded geometric controller; holds the position integrator.
class GeometricController {
 public:
  /// @p mass_kg and @p inertia_kg_m2 are the controller's model of the vehicle.
  GeometricController(const ControllerGains& gains, double mass_kg, const Vec3& inertia_kg_m2,
                      double gravity_m_s2);
  /// One control step of length @p dt_s.
  WrenchCommand update(const PlatformState& state, const PlatformReference& ref, double dt_s);
  /// Clears the integrator.
  void reset() { integral_.setZero(); }
  /// Adds a carried payload [kg] at @p r_B (its position relative to the platform's centre of
  /// mass, body frame [m]) to the controller's model: its mass in the thrust and the moment of
  /// its gravity and inertial force about the centre of mass in the torque (feed-forward).
  void setPayload(double mass_kg, const Vec3& r_B = Vec3::Zero()) {
    payload_kg_ = mass_kg;
    payload_r_B_ = r_B;
  }

 private:
  ControllerGains gains_;
  double mass_kg_;
  Vec3 inertia_;
  double gravity_;
  robot::FlatnessMap flatness_;
  Vec3 integral_ = Vec3::Zero();
  double payload_kg_ = 0.0;
  Vec3 payload_r_B_ = Vec3::Zero();
};

/// X-quadrotor allocation and rotor model. Rotor i sits at azimuth 45 + 90 i deg at distance
/// arm_length; rotors 0 and 2 spin counter-clockwise (reaction torque -z), 1 and 3 clockwise.
class RotorModel {
 public:
  explicit RotorModel(const robot::RotorParams& params);
  /// Per-rotor thrusts [N] realizing @p command through the inverse allocation, attitude
  /// first: at the rotor limits the collective thrust gives way before the torques do.
  std::array<double, 4> allocate(const WrenchCommand& command) const;
  /// Advances the motor speeds toward the commanded thrusts by @p dt_s (exact first-order lag,
  /// speed saturation) and returns the produced thrusts [N].
  std::array<double, 4> step(const std::array<double, 4>& thrust_cmd_n, double dt_s);
  /// Collective thrust and body torque of per-rotor thrusts.
  WrenchCommand wrench(const std::array<double, 4>& thrust_n) const;
  /// Sets every motor to the speed that produces @p thrust_n per rotor.
  void setSteady(double thrust_n);
  /// Rotor position in the body frame [m].
  Vec3 rotorPosition(int i) const;
  /// Current motor speeds [rad/s].
  const std::array<double, 4>& speeds() const { return speed_; }

 private:
  robot::RotorParams params_;
  Eigen::Matrix4d allocation_;  // [T, tau_x, tau_y, tau_z] = A f
  Eigen::Matrix4d allocation_inv_;
  std::array<double, 4> speed_{};
  double speed_min_, speed_max_;
};

}  // namespace talon::sim
