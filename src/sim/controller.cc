#include "talon/sim/controller.h"

#include <algorithm>
#include <cmath>

namespace talon::sim {

namespace {
Vec3 vee(const Mat3& m) {
  return Vec3(m(2, 1), m(0, 2), m(1, 0));
}
}  // namespace

GeometricController::GeometricController(const ControllerGains& gains, double mass_kg,
                                         const Vec3& inertia_kg_m2, double gravity_m_s2)
    : gains_(gains),
      mass_kg_(mass_kg),
      inertia_(inertia_kg_m2),
      gravity_(gravity_m_s2),
      flatness_(mass_kg, gravity_m_s2) {}

WrenchCommand GeometricController::update(const PlatformState& s, const PlatformReference& ref,
                                          double dt_s) {
  const Vec3 e_p = s.p_W - ref.p_W;
  const Vec3 e_v = s.v_W - ref.v_W;
  integral_ += e_p * dt_s;
  Vec3 i_term = gains_.integral.cwiseProduct(integral_);
  const double limit = gains_.integral_limit_m_s2;
  if (i_term.norm() > limit) {  // anti-windup: clamp the term and the state with it
    i_term *= limit / i_term.norm();
    for (int k = 0; k < 3; ++k)
      if (gains_.integral[k] > 0.0) integral_[k] = i_term[k] / gains_.integral[k];
  }
  // Desired acceleration and thrust vector.
  const Vec3 acc =
      -gains_.position.cwiseProduct(e_p) - gains_.velocity.cwiseProduct(e_v) - i_term + ref.a_W;
  const robot::FlatState desired = flatness_.forward(acc, ref.j_W);
  WrenchCommand cmd;
  cmd.thrust_n = (mass_kg_ + payload_kg_) * (acc + gravity_ * e3()).dot(s.R_WB.col(2));
  cmd.thrust_n = std::max(cmd.thrust_n, 0.0);
  // Attitude on SO(3): e_R = vee(R_d^T R - R^T R_d) / 2 -> body-rate command with feed-forward.
  const Mat3& R_d = desired.R_WB;
  const Vec3 e_R = 0.5 * vee(R_d.transpose() * s.R_WB - s.R_WB.transpose() * R_d);
  const Vec3 omega_ff = s.R_WB.transpose() * R_d * desired.omega_B_rad_s;
  const Vec3 omega_cmd = -gains_.attitude.cwiseProduct(e_R) + omega_ff;
  // Body-rate loop with gyroscopic compensation.
  const Vec3 alpha = -gains_.rate.cwiseProduct(s.omega_B - omega_cmd);
  // The payload is a point mass at r_B: it adds m_p (|r|^2 I - r r^T) to the inertia (0.36 kg
  // 25 cm below more than doubles the roll and pitch inertia) and, accelerated with the
  // platform, pulls on the arm with -m_p (a + g e3) at r_B, a moment that is cancelled (the
  // attitude loop has no integral: it would settle at a tilt error and the platform drift).
  Mat3 inertia = inertia_.asDiagonal();
  const Vec3& r = payload_r_B_;
  inertia += payload_kg_ * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  cmd.torque_B = inertia * alpha + s.omega_B.cross(inertia * s.omega_B) +
                 payload_kg_ * r.cross(s.R_WB.transpose() * (acc + gravity_ * e3()));
  return cmd;
}

RotorModel::RotorModel(const robot::RotorParams& params) : params_(params) {
  const double l = params.arm_length_m, k = params.yaw_moment_ratio_m;
  for (int i = 0; i < 4; ++i) {
    const Vec3 r = rotorPosition(i);
    const double spin = (i % 2 == 0) ? -1.0 : 1.0;  // reaction torque sign about +z
    allocation_.col(i) << 1.0, r.y(), -r.x(), spin * k;
  }
  (void)l;
  allocation_inv_ = allocation_.inverse();
  speed_min_ = std::sqrt(params.thrust_min_n / params.thrust_coeff);
  speed_max_ = std::sqrt(params.thrust_max_n / params.thrust_coeff);
  speed_.fill(speed_min_);
}

Vec3 RotorModel::rotorPosition(int i) const {
  const double a = deg2rad(45.0 + 90.0 * i);
  return params_.arm_length_m * Vec3(std::cos(a), std::sin(a), 0.0);
}

std::array<double, 4> RotorModel::allocate(const WrenchCommand& c) const {
  // Attitude first: the torque part is kept, the collective thrust is cut (or raised) to fit
  // the rotor limits; only if even that cannot fit are the torques scaled down.
  const Eigen::Vector4d f_tau =
      allocation_inv_ * Eigen::Vector4d(0.0, c.torque_B.x(), c.torque_B.y(), c.torque_B.z());
  const Eigen::Vector4d f_unit = allocation_inv_ * Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  // 1/4 each
  double scale = 1.0;
  const double span = f_tau.maxCoeff() - f_tau.minCoeff();
  const double room = params_.thrust_max_n - params_.thrust_min_n;
  if (span > room) scale = room / span;
  const Eigen::Vector4d tau = scale * f_tau;
  const double t_lo = (params_.thrust_min_n - tau.minCoeff()) / f_unit[0];
  const double t_hi = (params_.thrust_max_n - tau.maxCoeff()) / f_unit[0];
  const double thrust = std::clamp(c.thrust_n, t_lo, std::max(t_lo, t_hi));
  const Eigen::Vector4d f = thrust * f_unit + tau;
  std::array<double, 4> out;
  for (int i = 0; i < 4; ++i)
    out[i] = std::clamp(f[i], params_.thrust_min_n, params_.thrust_max_n);
  return out;
}

std::array<double, 4> RotorModel::step(const std::array<double, 4>& thrust_cmd_n, double dt_s) {
  const double alpha = 1.0 - std::exp(-dt_s / params_.motor_time_constant_s);
  std::array<double, 4> thrust;
  for (int i = 0; i < 4; ++i) {
    const double target = std::clamp(
        std::sqrt(std::max(thrust_cmd_n[i], 0.0) / params_.thrust_coeff), speed_min_, speed_max_);
    speed_[i] += alpha * (target - speed_[i]);
    thrust[i] = params_.thrust_coeff * speed_[i] * speed_[i];
  }
  return thrust;
}

WrenchCommand RotorModel::wrench(const std::array<double, 4>& thrust_n) const {
  const Eigen::Vector4d w =
      allocation_ * Eigen::Vector4d(thrust_n[0], thrust_n[1], thrust_n[2], thrust_n[3]);
  return {w[0], w.tail<3>()};
}

void RotorModel::setSteady(double thrust_n) {
  speed_.fill(std::clamp(std::sqrt(std::max(thrust_n, 0.0) / params_.thrust_coeff), speed_min_,
                         speed_max_));
}

}  // namespace talon::sim
