/// @file
/// Settings of the closed-loop simulator (DESIGN.md section 7), loaded from config/sim.yaml.
#pragma once

#include <string>

#include "talon/core/types.h"

namespace talon::sim {

/// Gains of the cascaded geometric controller (position -> attitude on SO(3) -> body rate).
struct ControllerGains {
  Vec3 position{12.0, 12.0, 16.0};  ///< k_p [1/s^2]
  Vec3 velocity{7.0, 7.0, 9.0};     ///< k_v [1/s]
  Vec3 integral{1.5, 1.5, 3.0};     ///< k_i on the position error [1/s^3] (payload, model error)
  double integral_limit_m_s = 0.6;  ///< bound of the integral term's acceleration [m/s^2]
  Vec3 attitude{12.0, 12.0, 6.0};   ///< k_R: attitude error -> body-rate command [1/s]
  Vec3 rate{20.0, 20.0, 10.0};      ///< k_omega: body-rate error -> angular acceleration [1/s]
};

/// Everything that shapes a rollout.
struct SimSettings {
  double timestep_s = 0.002;           ///< physics step [s], > 0
  int solver_iterations = 30;          ///< MuJoCo Newton solver iteration limit, >= 1
  double solver_tolerance = 1e-8;      ///< MuJoCo solver tolerance, > 0
  double reference_rate_hz = 100.0;    ///< rate at which the trajectory is sampled [Hz]
  double settle_s = 0.6;               ///< hover at the start before the trajectory begins [s]
  double hover_after_s = 1.0;          ///< hover at the end after the trajectory [s]
  ControllerGains gains;               ///< flight controller
  double servo_kp_nm_rad = 6.0;        ///< servo position gain [N m/rad]
  double servo_kd_nm_s_rad = 0.05;     ///< servo damping [N m s/rad]
  double gripper_lead_s = 0.06;        ///< the gripper closes this long before t_g [s]
  double gripper_force_n = 4.0;        ///< finger squeeze force limit [N] (small servo gripper)
  double gripper_open_m = 0.055;       ///< finger pad position from the centre when open [m]
  double finger_half_height_m = 0.02;  ///< finger pad half height [m]
  double object_mass_min_kg = 0.265;   ///< randomized object mass range [kg]
  double object_mass_max_kg = 0.455;
  double friction_min = 0.6;  ///< randomized object friction range
  double friction_max = 1.0;
  double placement_offset_m = 0.004;  ///< randomized object placement offset (uniform, x and y) [m]
  double contact_window_before_s =
      0.15;  ///< contact must happen within [t_g - before, t_g + after]
  double contact_window_after_s = 0.4;
  double lift_height_m = 0.01;   ///< "lifted": object bottom this far above its start [m]
  double crash_tilt_deg = 75.0;  ///< attitude beyond which the run is a crash [deg]

  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};

/// Loads and validates a simulator file (absent fields keep their defaults).
SimSettings loadSimSettings(const std::string& path);
/// Path of config/sim.yaml.
std::string defaultSimPath();

}  // namespace talon::sim
