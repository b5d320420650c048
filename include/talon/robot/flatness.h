/// @file
/// Differential flatness of the quadrotor for yaw 0, with a hand-written reverse-mode pass.
///
/// From the flat output's acceleration a and jerk j (world frame):
/// \f[ f = a + g e_3,\quad n = \|f\|,\quad z_B = f / n,\quad \dot z_B = (I - z_B z_B^T) j / n. \f]
/// R_B is the minimal rotation taking e_3 to z_B = (a, b, c) (about e_3 x z_B):
/// \f[ x_B = (1 - a^2/(1+c),\; -ab/(1+c),\; -a),\quad y_B = (-ab/(1+c),\; 1 - b^2/(1+c),\; -b), \f]
/// which is yaw-free and smooth short of inversion (c = -1). Body rates (\f$\dot R_B = R_B
/// [\omega_B]_\times\f$):
/// \f[ \omega_x = -y_B \cdot \dot z_B,\quad \omega_y = x_B \cdot \dot z_B,\quad
///     \omega_z = (b \dot z_{B,x} - a \dot z_{B,y}) / (1 + c). \f]
#pragma once

#include "talon/core/types.h"

namespace talon::robot {

/// The flatness map's outputs for one sample, with the intermediates its backward pass needs.
struct FlatState {
  double thrust_acc_m_s2 = 0.0;       ///< n = ||a + g e3|| [m/s^2]
  double thrust_n = 0.0;              ///< collective thrust m n [N]
  Vec3 z_B = Vec3::UnitZ();           ///< thrust direction (unit, world frame)
  Mat3 R_WB = Mat3::Identity();       ///< attitude: body to world
  Vec3 omega_B_rad_s = Vec3::Zero();  ///< body rates in F_B [rad/s]
  Vec3 z_B_rate = Vec3::Zero();       ///< d z_B / dt [1/s]
  Vec3 jerk_W = Vec3::Zero();         ///< the jerk input (kept for the backward pass) [m/s^3]
};

/// Gradient of a scalar loss with respect to the flatness outputs (the backward pass's input).
/// Fields left at zero contribute nothing.
struct FlatGradient {
  double thrust_acc = 0.0;      ///< dL / dn
  Vec3 z_B = Vec3::Zero();      ///< dL / dz_B
  Mat3 R_WB = Mat3::Zero();     ///< dL / dR_WB (entrywise)
  Vec3 omega_B = Vec3::Zero();  ///< dL / domega_B
};

/// The flatness map for a lumped mass @p mass_kg under gravity @p gravity_m_s2. Stateless:
/// forward() returns a FlatState, backward() consumes it. Allocation-free.
class FlatnessMap {
 public:
  FlatnessMap(double mass_kg, double gravity_m_s2) : mass_kg_(mass_kg), gravity_(gravity_m_s2) {}

  /// Thrust, attitude and body rates from world acceleration and jerk.
  FlatState forward(const Vec3& a_W, const Vec3& j_W) const;

  /// Reverse mode: maps dL/d(outputs) at @p state to dL/da (@p grad_a) and dL/dj (@p grad_j).
  void backward(const FlatState& state, const FlatGradient& grad, Vec3* grad_a, Vec3* grad_j) const;

  /// The lumped mass [kg].
  double massKg() const { return mass_kg_; }
  /// Gravity magnitude [m/s^2].
  double gravity() const { return gravity_; }

 private:
  double mass_kg_;
  double gravity_;
};

}  // namespace talon::robot
