#include "talon/opt/inspection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace talon::opt {

TrajectoryReport inspect(const WholeBodyProblem& problem, const VecX& z, double dt_s,
                         const UsableCriteria& criteria) {
  TrajectoryReport r;
  // A z the optimizer would refuse (1e6 s pieces, NaN) is not inspected: the loop below is
  // bounded by max_duration_s / dt_s.
  const std::string bad = guessProblem(problem.settings(), z);
  if (!bad.empty() || !(dt_s >= 1e-4)) {
    r.usable = false;
    r.failure = bad.empty() ? fmt::format("inspection step {} s below 1e-4 s", dt_s)
                            : "invalid trajectory: " + bad;
    return r;
  }
  traj::MincoS3 minco;
  problem.buildTrajectory(z, &minco);
  r.grasp = graspErrors(problem, z, &r.grasp_time_s);
  r.duration_s = minco.totalDuration();
  const robot::RobotParams& robot = problem.robot();
  const robot::PlanningLimits& lim = robot.limits;
  const scene::Scene& scene = problem.scene();
  const OptimizerSettings& settings = problem.settings();
  const robot::FlatnessMap& flat = problem.endEffector().flatness();
  const double inf = std::numeric_limits<double>::infinity();
  r.platform_clearance_m = r.arm_clearance_m = r.ee_table_clearance_m = r.ee_object_clearance_m =
      r.ground_clearance_m = inf;
  r.joint_limit_excess = -inf;
  const double range = robot.delta.joint_max_rad - robot.delta.joint_min_rad;
  const scene::Primitive object = scene.objectPrimitive();
  const double allowed_depth = scene.grasp.depth_m + settings.object_tolerance_m;

  const int steps = static_cast<int>(std::ceil(r.duration_s / dt_s));
  for (int s = 0; s <= steps; ++s) {
    const double t = std::min(s * dt_s, r.duration_s);
    const Vec6 p = minco.position(t), v = minco.velocity(t);
    const Vec6 a = minco.acceleration(t), j = minco.jerk(t);
    if (!p.allFinite() || !v.allFinite() || !a.allFinite() || !j.allFinite()) {
      r.usable = false;
      r.failure = fmt::format("non-finite state at t = {:.3f} s", t);
      return r;
    }
    const Vec3 p_b = p.head<3>(), p_D = p.tail<3>(), v_D = v.tail<3>();
    const robot::FlatState fs = flat.forward(a.head<3>(), j.head<3>());
    r.speed_ratio = std::max(r.speed_ratio, v.head<3>().norm() / lim.speed_max_m_s);
    r.thrust_max_ratio = std::max(r.thrust_max_ratio, fs.thrust_acc_m_s2 / lim.thrust_acc_max_m_s2);
    r.thrust_min_ratio = std::max(r.thrust_min_ratio, lim.thrust_acc_min_m_s2 / fs.thrust_acc_m_s2);
    r.tilt_ratio =
        std::max(r.tilt_ratio, std::acos(std::clamp(fs.z_B.z(), -1.0, 1.0)) / lim.tilt_max_rad);
    r.body_rate_ratio =
        std::max(r.body_rate_ratio, fs.omega_B_rad_s.head<2>().norm() / lim.body_rate_xy_max_rad_s);
    const robot::DeltaIkResult ik = problem.delta().inverse(p_D);
    r.arm_reachable = r.arm_reachable && ik.reachable;
    for (int k = 0; k < 3; ++k) {
      const double th = ik.joints_rad[k];
      r.joint_limit_excess = std::max(
          r.joint_limit_excess,
          std::max(robot.delta.joint_min_rad - th, th - robot.delta.joint_max_rad) / range);
    }
    const Vec3 rates = problem.delta().jointRates(p_D, v_D, ik.joints_rad);
    r.servo_rate_ratio =
        std::max(r.servo_rate_ratio, rates.cwiseAbs().maxCoeff() / lim.servo_rate_max_rad_s);
    const Vec3 p_mid = fs.R_WB * (robot.platform.p_B_D_m + 0.5 * p_D) + p_b;
    const Vec3 p_ee = fs.R_WB * (robot.platform.p_B_D_m + p_D) + p_b;
    r.platform_clearance_m =
        std::min(r.platform_clearance_m, scene.clearance(p_b) - robot.platform.collision_radius_m);
    r.arm_clearance_m =
        std::min(r.arm_clearance_m, scene.clearance(p_mid) - settings.arm_collision_radius_m);
    // Before t_g the fingertips, after it the carried object's bottom must clear the tables
    // (less the grasp's downward follow-through, UsableCriteria::carried_tolerance_m).
    const double below_grasp =
        t > r.grasp_time_s
            ? std::max(robot.delta.fingertip_below_grasp_m,
                       scene.object.size_m.z() - scene.grasp.depth_m - criteria.carried_tolerance_m)
            : robot.delta.fingertip_below_grasp_m;
    for (const scene::Primitive& table : scene.tables)
      r.ee_table_clearance_m =
          std::min(r.ee_table_clearance_m, table.signedDistance(p_ee) - below_grasp);
    for (const scene::Primitive& obstacle : scene.obstacles)
      r.arm_clearance_m = std::min(r.arm_clearance_m, obstacle.signedDistance(p_ee));
    r.ee_object_clearance_m =
        std::min(r.ee_object_clearance_m, object.signedDistance(p_ee) + allowed_depth);
    r.ground_clearance_m = std::min({r.ground_clearance_m,
                                     p_b.z() - scene.ground_z_m - robot.platform.collision_radius_m,
                                     p_ee.z() - scene.ground_z_m});
  }
  r.worst_limit_ratio = std::max({r.speed_ratio, r.thrust_max_ratio, r.thrust_min_ratio,
                                  r.tilt_ratio, r.body_rate_ratio, r.servo_rate_ratio});
  const double tol = 1.0 + criteria.limit_tolerance;
  auto fail = [&](const std::string& why) {
    if (r.failure.empty()) r.failure = why;
  };
  if (!z.allFinite()) fail("non-finite trajectory");
  if (r.grasp.position_m > criteria.position_m)
    fail(fmt::format("grasp position error {:.4f} m", r.grasp.position_m));
  if (r.grasp.velocity_m_s > criteria.velocity_m_s)
    fail(fmt::format("grasp velocity error {:.3f} m/s", r.grasp.velocity_m_s));
  if (r.grasp.thrust_direction_deg > criteria.thrust_direction_deg)
    fail(fmt::format("thrust direction error {:.2f} deg", r.grasp.thrust_direction_deg));
  if (r.speed_ratio > tol) fail("speed limit");
  if (r.thrust_max_ratio > tol || r.thrust_min_ratio > tol) fail("thrust limit");
  if (r.tilt_ratio > tol) fail("tilt limit");
  if (r.body_rate_ratio > tol) fail("body-rate limit");
  if (r.servo_rate_ratio > tol) fail("servo-rate limit");
  if (!r.arm_reachable) fail("arm out of its workspace");
  if (r.joint_limit_excess > criteria.limit_tolerance) fail("joint limit");
  if (r.platform_clearance_m < 0.0) fail("platform collision");
  if (r.arm_clearance_m < 0.0) fail("arm collision");
  if (r.ee_table_clearance_m < 0.0) fail("end effector into the table");
  if (r.ee_object_clearance_m < 0.0) fail("end effector through the object");
  if (r.ground_clearance_m < 0.0) fail("ground collision");
  r.usable = r.failure.empty();
  return r;
}

}  // namespace talon::opt
