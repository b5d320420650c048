#include "talon/robot/flatness.h"

#include <cmath>

namespace talon::robot {

FlatState FlatnessMap::forward(const Vec3& a_W, const Vec3& j_W) const {
  FlatState s;
  const Vec3 f(a_W.x(), a_W.y(), a_W.z() + gravity_);
  s.thrust_acc_m_s2 = f.norm();
  s.thrust_n = mass_kg_ * s.thrust_acc_m_s2;
  s.z_B = f / s.thrust_acc_m_s2;
  const double a = s.z_B.x(), b = s.z_B.y(), c = s.z_B.z();
  const double inv_s = 1.0 / (1.0 + c);
  s.R_WB << 1.0 - a * a * inv_s, -a * b * inv_s, a,  //
      -a * b * inv_s, 1.0 - b * b * inv_s, b,        //
      -a, -b, c;
  s.jerk_W = j_W;
  s.z_B_rate = (j_W - s.z_B * s.z_B.dot(j_W)) / s.thrust_acc_m_s2;
  const Vec3& zd = s.z_B_rate;
  s.omega_B_rad_s.x() = -s.R_WB.col(1).dot(zd);
  s.omega_B_rad_s.y() = s.R_WB.col(0).dot(zd);
  s.omega_B_rad_s.z() = (b * zd.x() - a * zd.y()) * inv_s;
  return s;
}

void FlatnessMap::backward(const FlatState& s, const FlatGradient& grad, Vec3* grad_a,
                           Vec3* grad_j) const {
  const double a = s.z_B.x(), b = s.z_B.y(), c = s.z_B.z();
  const double inv_s = 1.0 / (1.0 + c);
  const double inv_s2 = inv_s * inv_s;
  const Vec3 x_B = s.R_WB.col(0);
  const Vec3 y_B = s.R_WB.col(1);
  const Vec3& zd = s.z_B_rate;
  const double n = s.thrust_acc_m_s2;

  // Partials of x_B and y_B with respect to (a, b, c), one column each.
  Mat3 dx;
  dx << -2.0 * a * inv_s, 0.0, a * a * inv_s2,  //
      -b * inv_s, -a * inv_s, a * b * inv_s2,   //
      -1.0, 0.0, 0.0;
  Mat3 dy;
  dy << -b * inv_s, -a * inv_s, a * b * inv_s2,  //
      0.0, -2.0 * b * inv_s, b * b * inv_s2,     //
      0.0, -1.0, 0.0;

  // dL/dz_B (as if z_B were free) and dL/dzdot.
  Vec3 g_z = grad.z_B;
  g_z += dx.transpose() * grad.R_WB.col(0) + dy.transpose() * grad.R_WB.col(1) + grad.R_WB.col(2);
  const double wx = grad.omega_B.x(), wy = grad.omega_B.y(), wz = grad.omega_B.z();
  Vec3 g_zd = -wx * y_B + wy * x_B;
  g_zd.x() += wz * b * inv_s;
  g_zd.y() -= wz * a * inv_s;
  g_z += -wx * (dy.transpose() * zd) + wy * (dx.transpose() * zd);
  g_z.x() += -wz * zd.y() * inv_s;
  g_z.y() += wz * zd.x() * inv_s;
  g_z.z() += -wz * (b * zd.x() - a * zd.y()) * inv_s2;

  // zdot = (j - z (z . j)) / n.
  const double z_dot_gzd = s.z_B.dot(g_zd);
  *grad_j = (g_zd - s.z_B * z_dot_gzd) / n;
  g_z -= (s.z_B.dot(s.jerk_W) * g_zd + s.jerk_W * z_dot_gzd) / n;
  const double g_n = grad.thrust_acc - zd.dot(g_zd) / n;

  // z = f / n, n = ||f||.
  *grad_a = (g_z - s.z_B * s.z_B.dot(g_z)) / n + s.z_B * g_n;
}

}  // namespace talon::robot
