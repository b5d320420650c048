#include "talon/robot/robot_params.h"

#include "talon/core/config.h"
#include "talon/core/error.h"

namespace talon::robot {

void RobotParams::validate(const std::string& source) const {
  const FieldCheck root(source);

  const FieldCheck p = root.nested("platform");
  p.positive("mass_kg", platform.mass_kg);
  p.positive("gravity_m_s2", platform.gravity_m_s2);
  for (int i = 0; i < 3; ++i)
    p.positive("inertia_diag_kg_m2", platform.inertia_diag_kg_m2[i]);
  p.finite("p_B_D_m", platform.p_B_D_m);
  p.positive("collision_radius_m", platform.collision_radius_m);

  const FieldCheck r = root.nested("rotors");
  r.positive("arm_length_m", rotors.arm_length_m);
  r.nonNegative("thrust_min_n", rotors.thrust_min_n);
  r.less("thrust_min_n", rotors.thrust_min_n, "thrust_max_n", rotors.thrust_max_n);
  r.positive("thrust_coeff", rotors.thrust_coeff);
  r.positive("motor_time_constant_s", rotors.motor_time_constant_s);
  r.positive("yaw_moment_ratio_m", rotors.yaw_moment_ratio_m);

  const FieldCheck d = root.nested("delta");
  d.positive("base_radius_m", delta.base_radius_m);
  d.nonNegative("effector_radius_m", delta.effector_radius_m);
  d.positive("upper_arm_m", delta.upper_arm_m);
  d.positive("forearm_m", delta.forearm_m);
  d.inRange("joint_min_deg", rad2deg(delta.joint_min_rad), -180.0, 180.0);
  d.inRange("joint_max_deg", rad2deg(delta.joint_max_rad), -180.0, 180.0);
  d.less("joint_min_deg", delta.joint_min_rad, "joint_max_deg", delta.joint_max_rad);
  d.positive("servo_speed_max_rad_s", delta.servo_speed_max_rad_s);
  d.positive("servo_torque_max_nm", delta.servo_torque_max_nm);
  d.finite("home_D_m", delta.home_D_m);
  d.require(delta.home_D_m.z() < 0.0, "home_D_m",
            "the end effector must be below the base (z < 0)");
  d.finite("grasp_extension_m", delta.grasp_extension_m);
  d.require(delta.grasp_extension_m < 0.0, "grasp_extension_m", "must be < 0 (below the base)");

  const FieldCheck l = root.nested("limits");
  l.positive("speed_max_m_s", limits.speed_max_m_s);
  l.nonNegative("thrust_acc_min_m_s2", limits.thrust_acc_min_m_s2);
  l.less("thrust_acc_min_m_s2", limits.thrust_acc_min_m_s2, "thrust_acc_max_m_s2",
         limits.thrust_acc_max_m_s2);
  l.inRange("tilt_max_deg", rad2deg(limits.tilt_max_rad), 1e-3, 89.999);
  l.positive("body_rate_xy_max_rad_s", limits.body_rate_xy_max_rad_s);
  l.positive("servo_rate_max_rad_s", limits.servo_rate_max_rad_s);
  l.nonNegative("collision_margin_m", limits.collision_margin_m);
}

void readRobotParams(YamlReader& reader, RobotParams& params) {
  YamlReader p = reader.child("platform");
  p.read("mass_kg", params.platform.mass_kg);
  p.read("gravity_m_s2", params.platform.gravity_m_s2);
  p.read("inertia_diag_kg_m2", params.platform.inertia_diag_kg_m2);
  p.read("p_B_D_m", params.platform.p_B_D_m);
  p.read("collision_radius_m", params.platform.collision_radius_m);
  p.finish();

  YamlReader r = reader.child("rotors");
  r.read("arm_length_m", params.rotors.arm_length_m);
  r.read("thrust_min_n", params.rotors.thrust_min_n);
  r.read("thrust_max_n", params.rotors.thrust_max_n);
  r.read("thrust_coeff", params.rotors.thrust_coeff);
  r.read("motor_time_constant_s", params.rotors.motor_time_constant_s);
  r.read("yaw_moment_ratio_m", params.rotors.yaw_moment_ratio_m);
  r.finish();

  YamlReader d = reader.child("delta");
  d.read("base_radius_m", params.delta.base_radius_m);
  d.read("effector_radius_m", params.delta.effector_radius_m);
  d.read("upper_arm_m", params.delta.upper_arm_m);
  d.read("forearm_m", params.delta.forearm_m);
  d.readDegrees("joint_min_deg", params.delta.joint_min_rad);
  d.readDegrees("joint_max_deg", params.delta.joint_max_rad);
  d.read("servo_speed_max_rad_s", params.delta.servo_speed_max_rad_s);
  d.read("servo_torque_max_nm", params.delta.servo_torque_max_nm);
  d.read("home_D_m", params.delta.home_D_m);
  d.read("grasp_extension_m", params.delta.grasp_extension_m);
  d.finish();

  YamlReader l = reader.child("limits");
  l.read("speed_max_m_s", params.limits.speed_max_m_s);
  l.read("thrust_acc_min_m_s2", params.limits.thrust_acc_min_m_s2);
  l.read("thrust_acc_max_m_s2", params.limits.thrust_acc_max_m_s2);
  l.readDegrees("tilt_max_deg", params.limits.tilt_max_rad);
  l.read("body_rate_xy_max_rad_s", params.limits.body_rate_xy_max_rad_s);
  l.read("servo_rate_max_rad_s", params.limits.servo_rate_max_rad_s);
  l.read("collision_margin_m", params.limits.collision_margin_m);
  l.finish();
}

RobotParams loadRobotParams(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  RobotParams params;
  readRobotParams(reader, params);
  reader.finish();
  params.validate(path);
  return params;
}

std::string defaultRobotPath() {
  return std::string(TALON_SOURCE_DIR) + "/config/robot.yaml";
}

}  // namespace talon::robot
