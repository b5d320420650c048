#include "talon/robot/delta_arm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace talon::robot {

DeltaArm::DeltaArm(const DeltaArmParams& params)
    : params_(params), tool_(0.0, 0.0, params.tool_z_m) {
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

DeltaIkResult DeltaArm::inverse(const Vec3& p_grasp) const {
  const Vec3 p_D = plate(p_grasp);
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
  result.p_D_m = s[0] + q0 + offset * n + tool_;
  result.reachable = true;
  return result;
}

std::string DeltaArm::ikProblem(const Vec3& p_D, const DeltaIkResult& ik) const {
  if (!ik.reachable) {
    const DeltaMargins g = margins(p_D);
    for (int i = 0; i < 3; ++i)
      if (g[i] > 0.0 || !std::isfinite(g[i]))
        return fmt::format("outside the workspace: arm {} cannot reach", i);
    return "outside the workspace";
  }
  return ik.within_limits ? "" : "joint limit exceeded";
}

std::string DeltaArm::fkProblem(const DeltaFkResult& fk) {
  if (!fk.reachable) return "the forearms cannot close the chain for these joint angles";
  return fk.within_limits ? "" : "joint limit exceeded";
}

Mat3 DeltaArm::jointJacobian(const Vec3& p_grasp, const Vec3& joints_rad) const {
  const Vec3 p_D = plate(p_grasp);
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

namespace {
/// thetadot = (f . v) / (f . e1) and its gradients, with f the forearm vector, e1 = dE/dtheta
/// and e2 = d2E/dtheta2: df/dp = I - e1 j^T, d(e1)/dp = e2 j^T with j = f / (f . e1).
double rateWithGradient(const Vec3& f, const Vec3& e1, const Vec3& e2, const Vec3& v, Vec3* d_dp,
                        Vec3* d_dv) {
  const double den = f.dot(e1);
  const double rate = f.dot(v) / den;
  const Vec3 j_theta = f / den;
  if (d_dv != nullptr) *d_dv = j_theta;
  if (d_dp != nullptr) {
    const Vec3 dnum = v - v.dot(e1) * j_theta;
    const Vec3 dden = e1 - e1.dot(e1) * j_theta + f.dot(e2) * j_theta;
    *d_dp = (dnum - rate * dden) / den;
  }
  return rate;
}
}  // namespace

Vec3 DeltaArm::jointRates(const Vec3& p_grasp, const Vec3& v_D, const Vec3& joints_rad, Mat3* d_dp,
                          Mat3* d_dv) const {
  const Vec3 p_D = plate(p_grasp);
  Vec3 rates;
  const double la = params_.upper_arm_m;
  for (int i = 0; i < 3; ++i) {
    const double c = std::cos(joints_rad[i]), s = std::sin(joints_rad[i]);
    const Vec3 f = p_D + params_.effector_radius_m * radial_[i] - elbow(i, joints_rad[i]);
    Vec3 gp, gv;
    rates[i] =
        rateWithGradient(f, la * (-s * radial_[i] - c * e3()), la * (-c * radial_[i] + s * e3()),
                         v_D, d_dp != nullptr ? &gp : nullptr, d_dv != nullptr ? &gv : nullptr);
    if (d_dp != nullptr) d_dp->row(i) = gp.transpose();
    if (d_dv != nullptr) d_dv->row(i) = gv.transpose();
  }
  return rates;
}

DeltaMargins DeltaArm::margins(const Vec3& p_D, DeltaMarginJacobian* jacobian) const {
  ArmSample sample;
  analyze(p_D, Vec3::Zero(), &sample);
  if (jacobian != nullptr)
    for (int k = 0; k < 9; ++k)
      jacobian->row(k) = marginGradient(sample, k).transpose();
  return sample.margins;
}

void DeltaArm::analyze(const Vec3& p_grasp, const Vec3& v_D, ArmSample* out) const {
  const double la = params_.upper_arm_m;
  const double lf = params_.forearm_m;
  const double offset = params_.base_radius_m - params_.effector_radius_m;
  const Vec3 p_D = plate(p_grasp);
  out->p_D = p_grasp;
  out->v_D = v_D;
  out->reachable = p_D.allFinite();
  for (int i = 0; i < 3; ++i) {
    const double x = p_D.dot(radial_[i]) - offset;
    const double y = p_D.dot(tangential_[i]);
    const double z = p_D.z();
    const double k = x * x + y * y + z * z + la * la - lf * lf;
    const double rho2 = x * x + z * z;
    const double disc = 4.0 * la * la * rho2 - k * k;
    if (!(disc >= 0.0)) out->reachable = false;
    const double denom = std::sqrt(std::max(disc, 0.0)) - 2.0 * la * z;
    if (!(denom > 0.0)) out->reachable = false;
    const double t = (k - 2.0 * la * x) / denom;  // tan(theta / 2)
    const double theta = 2.0 * std::atan(t);
    const double inv = 1.0 / (1.0 + t * t);
    const double c = (1.0 - t * t) * inv, s = 2.0 * t * inv;
    out->joints_rad[i] = theta;
    out->margins[i] = k * k / (4.0 * la * la * rho2) - 1.0;
    out->margins[3 + i] = params_.joint_min_rad - theta;
    out->margins[6 + i] = theta - params_.joint_max_rad;
    const Vec3 e = shoulder(i) + la * (c * radial_[i] - s * e3());
    out->forearm[i] = p_D + params_.effector_radius_m * radial_[i] - e;
    out->elbow_rate[i] = la * (-s * radial_[i] - c * e3());
    out->elbow_accel[i] = la * (-c * radial_[i] + s * e3());
    out->denom[i] = out->forearm[i].dot(out->elbow_rate[i]);
    out->rates_rad_s[i] = out->forearm[i].dot(v_D) / out->denom[i];
    if (!(disc >= 0.0)) {
      // Out of reach: the joint angle is not defined, only the discriminant margin acts.
      out->margins[3 + i] = out->margins[6 + i] = -1.0;
      out->rates_rad_s[i] = 0.0;
    }
  }
}

Vec3 DeltaArm::marginGradient(const ArmSample& sample, int k) const {
  if (k >= 3) {
    const Vec3 g = jointGradient(sample, k % 3);
    return k < 6 ? Vec3(-g) : g;
  }
  const double la = params_.upper_arm_m;
  const double offset = params_.base_radius_m - params_.effector_radius_m;
  const Vec3 p = plate(sample.p_D);
  const double x = p.dot(radial_[k]) - offset, y = p.dot(tangential_[k]), z = p.z();
  const double kk = x * x + y * y + z * z + la * la - params_.forearm_m * params_.forearm_m;
  const double rho2 = x * x + z * z;
  const double scale = 1.0 / (4.0 * la * la * rho2);
  const double dg_dk = 2.0 * kk * scale;
  const double dg_drho2 = -kk * kk * scale / rho2;
  return (2.0 * x * (dg_dk + dg_drho2)) * radial_[k] + (2.0 * y * dg_dk) * tangential_[k] +
         (2.0 * z * (dg_dk + dg_drho2)) * e3();
}

void DeltaArm::rateGradient(const ArmSample& sample, int i, Vec3* d_dp, Vec3* d_dv) const {
  rateWithGradient(sample.forearm[i], sample.elbow_rate[i], sample.elbow_accel[i], sample.v_D, d_dp,
                   d_dv);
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
