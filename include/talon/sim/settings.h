/// @file
/// Settings of the closed-loop simulator, loaded from config/sim.yaml.
#pragma once

#include <algorithm>
#include <string>

#include "talon/core/schema.h"
#include "talon/core/types.h"

namespace talon::sim {

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The largest controller gain accepted, in its own unit: rotors answer in tens of
/// milliseconds, so no loop of a flight controller comes near (the defaults are 6 to 20); a
/// gain of 1e9 only makes every rollout diverge.
inline constexpr double kMaxGain = 1000.0;

/// Gains of the cascaded geometric controller (position -> attitude on SO(3) -> body rate).
#define TALON_GAIN_FIELDS(X)                                                                \
  X(Vec3, position, (Vec3(12.0, 12.0, 16.0)), "1/s^2", Range::closed(0.0, kMaxGain), "k_p") \
  X(Vec3, velocity, (Vec3(7.0, 7.0, 9.0)), "1/s", Range::closed(0.0, kMaxGain), "k_v")      \
  X(Vec3, integral, (Vec3(1.5, 1.5, 3.0)), "1/s^3", Range::closed(0.0, kMaxGain),           \
    "k_i on the position error (payload, model error)")                                     \
  X(double, integral_limit_m_s2, 0.6, "m/s^2", Range::closed(0.0, 100.0),                   \
    "bound of the integral term's acceleration")                                            \
  X(Vec3, attitude, (Vec3(12.0, 12.0, 6.0)), "1/s", Range::closed(0.0, kMaxGain),           \
    "k_R: attitude error -> body-rate command")                                             \
  X(Vec3, rate, (Vec3(20.0, 20.0, 10.0)), "1/s", Range::closed(0.0, kMaxGain),              \
    "k_omega: body-rate error -> angular acceleration")
struct ControllerGains {
  TALON_DECLARE_FIELDS(TALON_GAIN_FIELDS)
  static const Schema<ControllerGains>& schema();
};

/// How well the system knows the object's pose when it plans (the error the simulator draws
/// between the planned and the real placement).
enum class Perception {
  /// Motion capture, the paper's system (mocap + EKF): uniform +-3 mm in x and y and +-3 deg of
  /// yaw. Marker systems resolve markers to well under 1 mm; the bound covers the hand-placed
  /// markers' rigid-body calibration on a 6 cm box (3 mm over its 6 cm marker baseline ~ 3 deg).
  kMocap,
  /// Onboard vision, for robustness studies: +-1.5 cm and +-15 deg.
  kVision,
};

/// The pose error bounds of a perception profile.
struct PerceptionError {
  double offset_m;  ///< uniform in +- this in x and y [m]
  double yaw_deg;   ///< uniform in +- this [deg]
};
inline PerceptionError perceptionError(Perception p) {
  return p == Perception::kMocap ? PerceptionError{0.003, 3.0} : PerceptionError{0.015, 15.0};
}

/// Everything that shapes a rollout (config/sim.yaml).
#define TALON_SIM_FIELDS(X)                                                                     \
  X(double, timestep_s, 0.003, "s", Range::closed(1e-4, 0.01), "physics step")                  \
  X(int, solver_iterations, 30, "", Range::atLeast(1), "MuJoCo Newton solver iteration limit")  \
  X(double, solver_tolerance, 1e-8, "", Range::positive(), "MuJoCo solver tolerance")           \
  X(double, reference_rate_hz, 100.0, "Hz", Range::closed(1.0, 1000.0),                         \
    "rate at which the trajectory is sampled")                                                  \
  X(double, settle_s, 0.3, "s", Range::closed(0.0, 10.0),                                       \
    "hover at the start before the trajectory begins")                                          \
  X(double, hover_after_s, 0.5, "s", Range::closed(0.0, 10.0),                                  \
    "hover at the end after the trajectory")                                                    \
  X(double, max_reference_s, 60.0, "s", Range::leftOpen(0.0, 600.0),                            \
    "longest reference trajectory a rollout accepts")                                           \
  X(double, max_wall_s, 120.0, "s", Range::leftOpen(0.0, 3600.0),                               \
    "wall-time budget of one rollout; when it runs out the rollout ends as time_budget")        \
  X(ControllerGains, gains, {}, "", Range::unchecked(), "flight controller")                    \
  X(double, servo_kp_nm_rad, 6.0, "N m/rad", Range::positive(), "servo position gain")          \
  X(double, servo_kd_nm_s_rad, 0.05, "N m s/rad", Range::nonNegative(), "servo damping")        \
  X(double, gripper_servo_no_load_rpm, 103.0, "rpm", Range::positive(),                         \
    "gripper servo no-load speed (ROBOTIS XL330-M288-T, 5 V, e-manual): with the pinion, the "  \
    "pads' closing speed; the gripper starts closing so that the pads reach the nominal "       \
    "object at t_g (gripperLeadS)")                                                             \
  X(double, gripper_servo_stall_torque_nm, 0.52, "N m", Range::positive(),                      \
    "gripper servo stall torque (ROBOTIS XL330-M288-T, 5 V, e-manual)")                         \
  X(double, gripper_pinion_radius_m, 0.015, "m", Range::positive(),                             \
    "pitch radius of the rack-and-pinion that drives both fingers")                             \
  X(double, gripper_torque_fraction, 0.3, "", Range::closed(0.01, 1.0),                         \
    "servo current limit as a fraction of stall (continuous duty)")                             \
  X(double, object_mass_min_kg, 0.265, "kg", Range::leftOpen(0.0, 10.0),                        \
    "randomized object mass, lower")                                                            \
  X(double, object_mass_max_kg, 0.455, "kg", Range::leftOpen(0.0, 10.0),                        \
    "randomized object mass, upper")                                                            \
  X(double, friction_min, 0.6, "", Range::positive(), "randomized object friction, lower")      \
  X(double, friction_max, 1.0, "", Range::positive(), "randomized object friction, upper")      \
  X(Perception, perception, Perception::kMocap, "", Range::unchecked(),                         \
    "object pose error between plan and scene: mocap (+-3 mm, +-3 deg, the paper's motion "     \
    "capture) or vision (+-1.5 cm, +-15 deg)")                                                  \
  X(double, object_width_min_m, 0.05, "m", Range::positive(),                                   \
    "randomized box width and depth, lower")                                                    \
  X(double, object_width_max_m, 0.07, "m", Range::positive(),                                   \
    "randomized box width and depth, upper")                                                    \
  X(double, contact_window_before_s, 0.15, "s", Range::closed(0.0, 5.0),                        \
    "contact must happen within [t_g - before, t_g + after]")                                   \
  X(double, contact_window_after_s, 0.4, "s", Range::closed(0.0, 5.0),                          \
    "see contact_window_before_s")                                                              \
  X(double, lift_height_m, 0.005, "m", Range::positive(),                                       \
    "lift: the object raised this far off its support while held by both pads (complete: "      \
    "still held by both pads at the end, clear of the scene, no collision, crash or pressing)") \
  X(double, table_force_filter_s, 0.05, "s", Range::positive(),                                 \
    "time constant over which the pressing force is averaged")                                  \
  X(double, table_force_limit_n, 30.0, "N", Range::positive(),                                  \
    "object-table contact force above which the gripper pressed the object into the table")     \
  X(double, crash_tilt_deg, 75.0, "deg", Range::closed(10.0, 180.0),                            \
    "attitude beyond which the run is a crash")
struct SimSettings {
  TALON_DECLARE_FIELDS(TALON_SIM_FIELDS)
  static const Schema<SimSettings>& schema();

  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
  /// The finger squeeze force: stall torque x fraction / pinion radius [N].
  double gripperForceN() const {
    return gripper_servo_stall_torque_nm * gripper_torque_fraction / gripper_pinion_radius_m;
  }
  /// The pads' closing speed: no-load speed x pinion radius [m/s] (~0.16 m/s).
  double gripperPadSpeed() const {
    return gripper_servo_no_load_rpm * deg2rad(360.0) / 60.0 * gripper_pinion_radius_m;
  }
  /// How long before t_g the gripper starts closing: the pads' travel from @p open_m (the
  /// robot's gripper.open_m) to the faces of an object @p object_width_m wide, at
  /// gripperPadSpeed() [s] (0 if it is wider than open).
  double gripperLeadS(double open_m, double object_width_m) const {
    return std::max(0.0, open_m - 0.5 * object_width_m) / gripperPadSpeed();
  }
};

/// Loads and validates a simulator file (absent fields keep their defaults).
SimSettings loadSimSettings(const std::string& path);
/// Path of config/sim.yaml.
std::string defaultSimPath();

}  // namespace talon::sim

template <>
struct talon::EnumNames<talon::sim::Perception> {
  static constexpr const char* names[] = {"mocap", "vision"};
};
