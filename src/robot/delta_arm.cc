#include "talon/robot/delta_arm.h"

#include <algorithm>
#include <cmath>

namespace talon::robot {

DeltaArm::DeltaArm(const DeltaArmParams& params) : params_(params) {
  for (int i = 0; i < 3; ++i) {
    const double phi = deg2rad(120.0 * i);
    radial_[i] = Vec3(std::cos(phi), std::sin(phi), 0.0);
    tangential_[i] = Vec3(-std::sin(phi), std::cos(phi), 0.0);
  }
}

Vec3 DeltaArm::elbow(int arm, double theta_rad) const {
  return shoulder(arm) +
         params_.upper_arm_m * (std::cos(theta_rad) * radial_[arm] - std::sin(theta_rad) * e3());
}

namespace {
/// Arm-plane coordinates of a point for one arm and the closure quantities.
struct ArmPlane {
  double x, y, z;  // radial, tangential, vertical [m]
  double k;        // K = x^2 + y^2 + z^2 + L_a^2 - L_f^2 [m^2]
  double disc;     // Delta = 4 L_a^2 (x^2 + z^2) - K^2 [m^4]
};
}  // namespace

DeltaIkResult DeltaArm::inverse(const Vec3& p_D) const {
  const double la = params_.upper_arm_m;
  const double lf = params_.forearm_m;
  const double offset = params_.base_radius_m - params_.effector_radius_m;
  DeltaIkResult result;
  result.reachable = p_D.allFinite();
  for (int i = 0; i < 3; ++i) {
    const double x = p_D.dot(radial_[i]) - offset;
    const double y = p_D.dot(tangential_[i]);
    const double z = p_D.z();
    const double k = x * x + y * y + z * z + la * la - lf * lf;
    const double disc = 4.0 * la * la * (x * x + z * z) - k * k;
    if (!(disc >= 0.0)) result.reachable = false;
    const double denom = std::sqrt(std::max(disc, 0.0)) - 2.0 * la * z;
    if (!(denom > 0.0)) result.reachable = false;
    result.joints_rad[i] = 2.0 * std::atan((k - 2.0 * la * x) / denom);
  }
  result.within_limits = result.joints_rad.allFinite() &&
                         (result.joints_rad.array() >= params_.joint_min_rad).all() &&
                         (result.joints_rad.array() <= params_.joint_max_rad).all();
  return result;
}

DeltaFkResult DeltaArm::forward(const Vec3& joints_rad) const {
  DeltaFkResult result;
  result.within_limits = joints_rad.allFinite() &&
                         (joints_rad.array() >= params_.joint_min_rad).all() &&
                         (joints_rad.array() <= params_.joint_max_rad).all();
  if (!joints_rad.allFinite()) return result;
  // Sphere centres S_i = E_i - r_e u_i, all of radius L_f; p is their lower intersection.
  Vec3 s[3];
  for (int i = 0; i < 3; ++i)
    s[i] = elbow(i, joints_rad[i]) - params_.effector_radius_m * radial_[i];
  const Vec3 a = s[1] - s[0];
  const Vec3 b = s[2] - s[0];
  const Vec3 n = a.cross(b);
  const double n2 = n.squaredNorm();
  if (n2 < 1e-24) return result;  // collinear centres: no unique solution
  // Circumcentre of (s0, s1, s2) relative to s0, then along the normal to radius L_f.
  const Vec3 q0 = (a.squaredNorm() * b - b.squaredNorm() * a).cross(n) / (2.0 * n2);
  const double h2 = params_.forearm_m * params_.forearm_m - q0.squaredNorm();
  if (h2 < 0.0) return result;
  double offset = std::sqrt(h2 / n2);
  if (n.z() > 0.0) offset = -offset;  // the lower of the two intersections
  result.p_D_m = s[0] + q0 + offset * n;
  result.reachable = true;
  return result;
}

Mat3 DeltaArm::jointJacobian(const Vec3& p_D, const Vec3& joints_rad) const {
  Mat3 jac;
  for (int i = 0; i < 3; ++i) {
    const double theta = joints_rad[i];
    const Vec3 forearm = p_D + params_.effector_radius_m * radial_[i] - elbow(i, theta);
    const Vec3 elbow_rate =
        params_.upper_arm_m * (-std::sin(theta) * radial_[i] - std::cos(theta) * e3());
    jac.row(i) = forearm.transpose() / forearm.dot(elbow_rate);
  }
  return jac;
}

DeltaMargins DeltaArm::margins(const Vec3& p_D, DeltaMarginJacobian* jacobian) const {
  const double la = params_.upper_arm_m;
  const double lf = params_.forearm_m;
  const double offset = params_.base_radius_m - params_.effector_radius_m;
  DeltaMargins g;
  for (int i = 0; i < 3; ++i) {
    const double x = p_D.dot(radial_[i]) - offset;
    const double y = p_D.dot(tangential_[i]);
    const double z = p_D.z();
    const double k = x * x + y * y + z * z + la * la - lf * lf;
    const double rho2 = x * x + z * z;
    const double c = k / (2.0 * la * std::sqrt(rho2));
    g[i] = c * c - 1.0;
    if (jacobian != nullptr) {
      // g = K^2 / (4 L_a^2 rho^2) - 1.
      const double scale = 1.0 / (4.0 * la * la * rho2);
      const double dg_dk = 2.0 * k * scale;
      const double dg_drho2 = -k * k * scale / rho2;
      const double dx = dg_dk * 2.0 * x + dg_drho2 * 2.0 * x;
      const double dy = dg_dk * 2.0 * y;
      const double dz = dg_dk * 2.0 * z + dg_drho2 * 2.0 * z;
      jacobian->row(i) = (dx * radial_[i] + dy * tangential_[i] + dz * e3()).transpose();
    }
  }
  const DeltaIkResult ik = inverse(p_D);
  for (int i = 0; i < 3; ++i) {
    g[3 + i] = params_.joint_min_rad - ik.joints_rad[i];
    g[6 + i] = ik.joints_rad[i] - params_.joint_max_rad;
  }
  if (jacobian != nullptr) {
    const Mat3 jac = jointJacobian(p_D, ik.joints_rad);
    jacobian->middleRows<3>(3) = -jac;
    jacobian->middleRows<3>(6) = jac;
  }
  return g;
}

double DeltaArm::feasibilityMargin(const Vec3& p_D, Vec3* gradient, double sharpness) const {
  DeltaMarginJacobian jac;
  const DeltaMargins g = margins(p_D, gradient != nullptr ? &jac : nullptr);
  const double g_max = g.maxCoeff();
  const DeltaMargins w = (sharpness * (g.array() - g_max)).exp().matrix();
  const double sum = w.sum();
  if (gradient != nullptr) *gradient = jac.transpose() * (w / sum);
  return g_max + std::log(sum) / sharpness;
}

}  // namespace talon::robot
