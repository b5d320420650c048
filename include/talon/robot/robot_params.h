/// @file
/// Parameters of the aerial manipulator: a quadrotor (lumped for planning) carrying a 3-DoF
/// rotary delta arm and a gripper. Loaded from config/robot.yaml; every field in SI units
/// unless its name says otherwise (angles are radians in the struct and degrees in the file).
#pragma once

#include <string>

#include "talon/core/types.h"

namespace talon {
class YamlReader;
}

namespace talon::robot {

/// The quadrotor platform, lumped for planning (the simulator splits the arm off).
struct PlatformParams {
  double mass_kg = 1.8;        ///< total mass: platform, battery, arm, gripper [kg], > 0
  double gravity_m_s2 = 9.81;  ///< gravity magnitude [m/s^2], > 0
  Vec3 inertia_diag_kg_m2{0.015, 0.015, 0.028};  ///< body inertia diagonal [kg m^2], > 0
  Vec3 p_B_D_m{0.0, 0.0, -0.04};     ///< delta-frame origin in the body frame, ^B p_D [m]
  double collision_radius_m = 0.22;  ///< radius of the platform's collision sphere [m], > 0
};

/// The four rotors of the X quadrotor (used by the simulator and the thrust limits).
struct RotorParams {
  double arm_length_m = 0.2;            ///< rotor distance from the body centre [m], > 0
  double thrust_min_n = 0.0;            ///< minimum thrust per rotor [N], >= 0
  double thrust_max_n = 12.0;           ///< maximum thrust per rotor [N], > thrust_min_n
  double thrust_coeff = 1.2e-5;         ///< k_f in f = k_f w^2 [N s^2/rad^2], > 0
  double motor_time_constant_s = 0.03;  ///< first-order motor lag [s], > 0
  double yaw_moment_ratio_m = 0.016;    ///< rotor drag torque / thrust [m], > 0
};

/// The rotary delta arm. Arm i (i = 0, 1, 2) sits at azimuth 120 deg * i from x_D; joint angle 0
/// is the upper arm horizontal pointing outward, positive rotates it downward.
struct DeltaArmParams {
  double base_radius_m = 0.08;       ///< shoulder-joint circle radius R_b [m], > 0
  double effector_radius_m = 0.025;  ///< forearm attachment circle on the end plate r_e [m], >= 0
  double upper_arm_m = 0.10;         ///< upper-arm length L_a [m], > 0
  double forearm_m = 0.16;           ///< forearm length L_f [m], > 0
  double joint_min_rad = deg2rad(-45.0);  ///< lower joint limit [rad] (file: degrees)
  double joint_max_rad = deg2rad(95.0);   ///< upper joint limit [rad] (file: degrees), > min
  double servo_speed_max_rad_s = 5.0;     ///< servo speed limit [rad/s], > 0 (XL430 class)
  double servo_torque_max_nm = 1.4;       ///< servo stall torque [N m], > 0 (XL430 class)
  Vec3 home_D_m{0.0, 0.0, -0.10};         ///< end-effector home position in F_D [m]
  double grasp_extension_m = -0.20;       ///< end-effector z in F_D at the grasp [m], < 0
};

/// Default planning limits (the optimizer's constraints).
struct PlanningLimits {
  double speed_max_m_s = 5.0;           ///< platform speed bound [m/s], > 0
  double thrust_acc_min_m_s2 = 3.0;     ///< lower bound on ||a + g e3|| [m/s^2], >= 0
  double thrust_acc_max_m_s2 = 15.0;    ///< upper bound on ||a + g e3|| [m/s^2], > min
  double tilt_max_rad = deg2rad(45.0);  ///< tilt bound [rad] (file: degrees), in (0, 90 deg)
  double body_rate_xy_max_rad_s = 3.0;  ///< roll/pitch body-rate bound [rad/s], > 0
  double servo_rate_max_rad_s = 5.0;    ///< servo-rate bound used in planning [rad/s], > 0
  double collision_margin_m = 0.03;     ///< clearance kept from the scene [m], >= 0
};

/// Everything that describes the robot.
struct RobotParams {
  PlatformParams platform;  ///< lumped platform (file section `platform`)
  RotorParams rotors;       ///< rotors and motors (file section `rotors`)
  DeltaArmParams delta;     ///< delta arm (file section `delta`)
  PlanningLimits limits;    ///< planning limits (file section `limits`)

  /// Throws ConfigError naming @p source and the first offending field.
  void validate(const std::string& source = "<defaults>") const;
};

/// Loads a robot file (absent fields keep their defaults) and validates it.
/// Throws ConfigError naming the file and the field.
RobotParams loadRobotParams(const std::string& path);

/// Reads robot fields from an already-open YAML mapping (no validation).
void readRobotParams(YamlReader& reader, RobotParams& params);

/// Path of the default robot file shipped in the repository (config/robot.yaml).
std::string defaultRobotPath();

}  // namespace talon::robot
