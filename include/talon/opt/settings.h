/// @file
/// Settings of the whole-body optimizer (DESIGN.md section 5), loaded from config/optimizer.yaml.
#pragma once

#include <string>

namespace talon {
class YamlReader;
}

namespace talon::opt {

/// The progressive objectives of `eq:progressive_objectives`.
enum class ObjectiveLevel {
  kJ0 = 0,  ///< basic flight objective (energy, time, penalties)
  kJ1 = 1,  ///< + end-effector position at t_g
  kJ2 = 2,  ///< + end-effector velocity at t_g
  kJ3 = 3,  ///< + thrust direction at t_g (the full objective)
};

/// Weights of the sampled penalty terms (each multiplies a smoothed hinge of the violation,
/// integrated over time) [cost / (violation unit * s)].
struct PenaltyWeights {
  double speed = 1e3;               ///< ||v_b||^2 - v_max^2 [m^2/s^2]
  double thrust = 1e3;              ///< n - n_max, n_min - n [m/s^2]
  double tilt = 1e4;                ///< cos(tilt_max) - z_B,z [-]
  double body_rate = 1e3;           ///< omega_x^2 + omega_y^2 - omega_max^2 [rad^2/s^2]
  double arm_feasibility = 1e4;     ///< delta discriminant [-] and joint-limit [rad] margins
  double servo_rate = 1e3;          ///< thetadot_i^2 - thetadot_max^2 [rad^2/s^2]
  double platform_collision = 1e5;  ///< (r_platform + margin) - distance [m]
  double arm_collision = 1e5;       ///< (r_arm + margin) - distance of the arm midpoint [m]
  double ground = 1e5;              ///< clearance of platform and end effector to the ground [m]
  double ee_penetration =
      1e5;  ///< end effector into the table or deeper than the grasp into the object [m]
};

/// L-BFGS parameters (LBFGSpp).
struct LbfgsSettings {
  int memory = 16;           ///< number of correction pairs, in [3, 64]
  int max_iterations = 400;  ///< iteration limit, >= 1
  double g_epsilon = 1e-5;   ///< converged when ||g|| <= g_epsilon * max(1, ||x||), > 0
  int past = 3;              ///< window for the relative-decrease test, >= 0 (0 = off)
  double delta =
      1e-4;  ///< converged when the objective fell by < delta (relative) over `past` iterations
  int max_linesearch = 60;  ///< line-search trials per iteration, >= 1
};

/// Everything that defines the numerical objective and the solver.
struct OptimizerSettings {
  int pieces = 6;                 ///< M, number of MINCO pieces (M - 1 waypoints), >= 2
  int grasp_waypoint = 3;         ///< 1-based index of the grasp waypoint: t_g = T_1 + ... + T_g
  int samples_per_piece = 16;     ///< N, penalty samples per piece (trapezoidal), >= 2
  double energy_weight = 1.0;     ///< weight of the jerk energy [-]
  double time_weight = 100.0;     ///< rho, weight of the total duration [1/s]
  double hinge_smoothing = 1e-2;  ///< mu of the C^2 hinge [violation units]
  PenaltyWeights weights;         ///< sampled penalty weights
  double grasp_position_weight = 1e5;              ///< lambda_e [1/m^2]
  double grasp_velocity_weight = 1e3;              ///< lambda_v [s^2/m^2]
  double grasp_orientation_weight = 30;            ///< lambda_o [s^4/m^2]
  ObjectiveLevel objective = ObjectiveLevel::kJ3;  ///< which progressive objective
  double arm_collision_radius_m = 0.05;            ///< radius around the arm midpoint [m], >= 0
  double finger_clearance_m = 0.03;  ///< fingertips below the end-effector point [m], >= 0
  double object_tolerance_m =
      0.005;  ///< extra depth allowed into the object beyond the grasp depth [m]
  double duration_scale_s = 1.0;  ///< T(0) of the duration map [s], > 0
  LbfgsSettings lbfgs;            ///< solver parameters
  /// tau_J: an optimized trajectory "passes" when J <= tau_J (calibrated, see the config).
  double tau_J = 1e9;
  /// tau_iter: the iteration target of Online Evolution (calibrated, see the config).
  int tau_iter = 100;

  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};

/// Reads the settings from a YAML mapping (absent keys keep their defaults).
void readOptimizerSettings(YamlReader& reader, OptimizerSettings& settings);
/// Loads and validates an optimizer file.
OptimizerSettings loadOptimizerSettings(const std::string& path);
/// Path of the default optimizer file (config/optimizer.yaml).
std::string defaultOptimizerPath();

}  // namespace talon::opt
