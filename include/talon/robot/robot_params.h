/// @file
/// Parameters of the aerial manipulator: a quadrotor (lumped for planning) carrying a 3-DoF
/// rotary delta arm and a gripper. Loaded from config/robot.yaml; every field in SI units
/// unless its name says otherwise (angles are radians in the struct and degrees in the file).
#pragma once

#include <string>
#include <vector>

#include "talon/core/schema.h"
#include "talon/core/types.h"

namespace talon::robot {

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The quadrotor platform, lumped for planning (the simulator splits the arm off).
#define TALON_PLATFORM_FIELDS(X)                                                                 \
  X(double, mass_kg, 1.8, "kg", Range::leftOpen(0.0, 100.0),                                     \
    "total mass: platform, battery, arm, gripper, lumped for planning")                          \
  X(double, gravity_m_s2, 9.81, "m/s^2", Range::leftOpen(0.0, 100.0), "gravity magnitude")       \
  X(Vec3, inertia_diag_kg_m2, (Vec3(0.015, 0.015, 0.028)), "kg m^2", Range::leftOpen(0.0, 10.0), \
    "body inertia diagonal (simulator)")                                                         \
  X(Vec3, p_B_D_m, (Vec3(0.0, 0.0, -0.04)), "m", Range::finite(),                                \
    "delta-frame origin in the body frame, ^B p_D")                                              \
  X(double, collision_radius_m, 0.22, "m", Range::leftOpen(0.0, 5.0),                            \
    "radius of the platform's collision sphere (planning)")
struct PlatformParams {
  TALON_DECLARE_FIELDS(TALON_PLATFORM_FIELDS)
  static const Schema<PlatformParams>& schema();
};

/// The four rotors of the X quadrotor (used by the simulator and the thrust limits).
#define TALON_ROTOR_FIELDS(X)                                                                      \
  X(double, arm_length_m, 0.2, "m", Range::leftOpen(0.0, 5.0),                                     \
    "rotor distance from the body centre")                                                         \
  X(double, thrust_min_n, 0.0, "N", Range::nonNegative(), "minimum thrust per rotor")              \
  X(double, thrust_max_n, 12.0, "N", Range::leftOpen(0.0, 1e4), "maximum thrust per rotor, > min") \
  X(double, thrust_coeff, 1.2e-5, "N s^2/rad^2", Range::positive(), "k_f in f = k_f w^2")          \
  X(double, motor_time_constant_s, 0.03, "s", Range::positive(), "first-order motor lag")          \
  X(double, yaw_moment_ratio_m, 0.016, "m", Range::positive(), "rotor drag torque / thrust")
struct RotorParams {
  TALON_DECLARE_FIELDS(TALON_ROTOR_FIELDS)
  static const Schema<RotorParams>& schema();
};

/// The rotary delta arm. Arm i (i = 0, 1, 2) sits at azimuth 120 deg * i from x_D; joint angle 0
/// is the upper arm horizontal pointing outward, positive rotates it downward. Joint limits are
/// radians in the struct and degrees in the file.
#define TALON_DELTA_FIELDS(X)                                                                    \
  X(double, base_radius_m, 0.08, "m", Range::positive(), "shoulder-joint circle radius R_b")     \
  X(double, effector_radius_m, 0.025, "m", Range::nonNegative(),                                 \
    "forearm attachment circle on the end plate r_e")                                            \
  X(double, upper_arm_m, 0.10, "m", Range::positive(), "upper-arm length L_a")                   \
  X(double, forearm_m, 0.16, "m", Range::positive(), "forearm length L_f")                       \
  X(double, joint_min_rad, deg2rad(-45.0), "deg", Range::closed(-180.0, 180.0),                  \
    "lower joint limit; 0 = upper arm horizontal, positive = downward")                          \
  X(double, joint_max_rad, deg2rad(95.0), "deg", Range::closed(-180.0, 180.0),                   \
    "upper joint limit, > lower")                                                                \
  X(double, servo_speed_max_rad_s, 5.0, "rad/s", Range::positive(),                              \
    "servo speed limit (DYNAMIXEL XL430 class)")                                                 \
  X(double, servo_torque_max_nm, 1.4, "N m", Range::positive(),                                  \
    "servo stall torque (XL430 class)")                                                          \
  X(double, tool_z_m, -0.05, "m", Range::closed(-0.2, 0.0),                                      \
    "grasp point (between the finger pads) below the end plate, in F_D; the arm's end-effector " \
    "point is the grasp point")                                                                  \
  X(double, fingertip_below_grasp_m, 0.02, "m", Range::nonNegative(),                            \
    "how far the finger pads reach below the grasp point")                                       \
  X(Vec3, home_D_m, (Vec3(0.0, 0.0, -0.15)), "m", Range::finite(),                               \
    "end-effector home position in F_D (start and end of every trajectory), z < 0")              \
  X(double, grasp_extension_m, -0.25, "m", Range::finite(),                                      \
    "end-effector z in F_D at the grasp, < 0")
struct DeltaArmParams {
  TALON_DECLARE_FIELDS(TALON_DELTA_FIELDS)
  static const Schema<DeltaArmParams>& schema();
};

/// The gripper: two box pads that close along y_D towards the grasp point (the one geometry the
/// planner's clearances, the inspection and the simulator's model use).
#define TALON_GRIPPER_FIELDS(X)                                                               \
  X(double, open_m, 0.055, "m", Range::positive(),                                            \
    "pad centre from the grasp point along y_D when open")                                    \
  X(double, pad_half_length_m, 0.015, "m", Range::positive(), "pad half-extent along x_D")    \
  X(double, pad_half_thickness_m, 0.004, "m", Range::positive(), "pad half-extent along y_D") \
  X(double, pad_top_below_plate_m, 0.006, "m", Range::nonNegative(),                          \
    "pad top below the end plate (the pad bottom is delta.fingertip_below_grasp_m below the " \
    "grasp point)")
struct GripperParams {
  TALON_DECLARE_FIELDS(TALON_GRIPPER_FIELDS)
  static const Schema<GripperParams>& schema();
};

/// Default planning limits (the optimizer's constraints).
#define TALON_LIMIT_FIELDS(X)                                                                      \
  X(double, speed_max_m_s, 5.0, "m/s", Range::positive(), "platform speed bound")                  \
  X(double, thrust_acc_min_m_s2, 3.0, "m/s^2", Range::nonNegative(),                               \
    "lower bound on ||a + g e3||")                                                                 \
  X(double, thrust_acc_max_m_s2, 15.0, "m/s^2", Range::positive(),                                 \
    "upper bound on ||a + g e3||, > min")                                                          \
  X(double, tilt_max_rad, deg2rad(45.0), "deg", Range::closed(1e-3, 89.999),                       \
    "bound on the angle between z_B and world z")                                                  \
  X(double, body_rate_xy_max_rad_s, 3.0, "rad/s", Range::positive(), "roll/pitch body-rate bound") \
  X(double, servo_rate_max_rad_s, 5.0, "rad/s", Range::positive(),                                 \
    "delta joint-rate bound used in planning")                                                     \
  X(double, collision_margin_m, 0.03, "m", Range::nonNegative(),                                   \
    "clearance kept from tables, objects and obstacles")
struct PlanningLimits {
  TALON_DECLARE_FIELDS(TALON_LIMIT_FIELDS)
  static const Schema<PlanningLimits>& schema();
};

/// Everything that describes the robot (config/robot.yaml).
#define TALON_ROBOT_FIELDS(X)                                                \
  X(PlatformParams, platform, {}, "", Range::unchecked(), "lumped platform") \
  X(RotorParams, rotors, {}, "", Range::unchecked(), "rotors and motors")    \
  X(DeltaArmParams, delta, {}, "", Range::unchecked(), "delta arm")          \
  X(GripperParams, gripper, {}, "", Range::unchecked(), "gripper pads")      \
  X(PlanningLimits, limits, {}, "", Range::unchecked(), "planning limits")
struct RobotParams {
  TALON_DECLARE_FIELDS(TALON_ROBOT_FIELDS)
  static const Schema<RobotParams>& schema();

  /// Throws ConfigError naming @p source and the first offending field.
  void validate(const std::string& source = "<defaults>") const;
};

/// The 16 corners of both open pads relative to the grasp point, in F_D (parallel to the body
/// frame) [m]: x +-pad_half_length, y +-(open -+ pad_half_thickness), z from the fingertip
/// (-fingertip_below_grasp_m) to the pad top.
std::vector<Vec3> padCorners(const RobotParams& robot);

/// The platform's solid shapes, one definition for the MJCF model and the planner: a central box
/// of these half sizes and four rotor discs (radius, half thickness) at the arm ends [m].
inline constexpr double kBodyHalfWidthM = 0.09, kBodyHalfHeightM = 0.025;
inline constexpr double kRotorRadiusM = 0.065, kRotorHalfThicknessM = 0.006;

/// A sphere of a collision model [m].
struct CollisionSphere {
  Vec3 center_m = Vec3::Zero();
  double radius_m = 0.0;
};
/// Spheres covering the platform's body box, booms and rotor discs, in the body frame: a 3 x 3
/// grid over the box, one sphere per boom and a ring of six per rotor (their envelope is the
/// disc's radius in the rotor plane, 2 cm above and below it).
std::vector<CollisionSphere> platformSpheres(const RobotParams& robot);
/// Spheres covering the end plate, its finger bar and the open finger pads, relative to the
/// grasp point in F_D (parallel to the body frame).
std::vector<CollisionSphere> effectorSpheres(const RobotParams& robot);

/// The body-frame height midway between the top of the platform's spheres and the bottom of
/// the gripper's with the arm at home [m] (negative: the arm hangs below). A gate crossing
/// centres this profile in the opening.
double foldedProfileMidZ(const RobotParams& robot);

/// Loads a robot file (absent fields keep their defaults) and validates it.
/// Throws ConfigError naming the file and the field.
RobotParams loadRobotParams(const std::string& path);

/// Path of the default robot file shipped in the repository (config/robot.yaml).
std::string defaultRobotPath();

}  // namespace talon::robot
