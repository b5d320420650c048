/// @file
/// Settings of the whole-body optimizer (`eq:aerial_grasping_problem`), loaded from
/// config/optimizer.yaml.
#pragma once

#include <limits>
#include <string>

#include "talon/core/schema.h"
#include "talon/traj/z_layout.h"

namespace talon::opt {

/// The progressive objectives of `eq:progressive_objectives`.
enum class ObjectiveLevel {
  kJ0 = 0,  ///< basic flight objective (energy, time, penalties)
  kJ1 = 1,  ///< + end-effector position at t_g
  kJ2 = 2,  ///< + end-effector velocity at t_g
  kJ3 = 3,  ///< + thrust direction at t_g (the full objective)
};

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// Weights of the sampled penalty terms: each multiplies a smoothed hinge of the violation,
/// integrated over time [cost / (violation unit * s)].
#define TALON_PENALTY_WEIGHT_FIELDS(X)                                                     \
  X(double, speed, 1e3, "", Range::nonNegative(), "on ||v_b||^2 - v_max^2 [m^2/s^2]")      \
  X(double, thrust, 1e3, "", Range::nonNegative(), "on n - n_max and n_min - n [m/s^2]")   \
  X(double, tilt, 1e4, "", Range::nonNegative(), "on cos(tilt_max) - z_B,z [-]")           \
  X(double, body_rate, 1e3, "", Range::nonNegative(),                                      \
    "on omega_x^2 + omega_y^2 - omega_max^2 [rad^2/s^2]")                                  \
  X(double, arm_feasibility, 1e4, "", Range::nonNegative(),                                \
    "on the delta discriminant [-] and joint-limit [rad] margins")                         \
  X(double, servo_rate, 1e3, "", Range::nonNegative(), "on thetadot_i^2 - thetadot_max^2") \
  X(double, platform_collision, 1e5, "", Range::nonNegative(),                             \
    "on (r_platform + margin) - distance [m]")                                             \
  X(double, arm_collision, 1e5, "", Range::nonNegative(),                                  \
    "on (r_arm + margin) - distance of the arm midpoint [m]")                              \
  X(double, ground, 1e5, "", Range::nonNegative(),                                         \
    "on the ground clearance of platform and end effector [m]")                            \
  X(double, ee_penetration, 1e5, "", Range::nonNegative(),                                 \
    "on the end effector into the table or deeper than the grasp into the object [m]")
struct PenaltyWeights {
  TALON_DECLARE_FIELDS(TALON_PENALTY_WEIGHT_FIELDS)
  static const Schema<PenaltyWeights>& schema();
};

/// The gate task's terms (scene task gate; unused by the grasp): at the crossing time t_g the
/// platform at the gate's centre, offset along the short axis by the centre of the folded
/// whole-body profile, and its thrust axis along the short axis; along the trajectory the
/// platform, arm and gripper spheres clear of the bars.
#define TALON_GATE_TERM_FIELDS(X)                                                    \
  X(double, position_weight, 1e5, "1/m^2", Range::nonNegative(),                     \
    "on the platform's distance to its crossing point at t_g")                       \
  X(double, orientation_weight, 30.0, "s^4/m^2", Range::nonNegative(),               \
    "on ||f - ||f|| z_G||^2 at t_g, f the thrust per unit mass, z_G the short axis") \
  X(double, clearance_weight, 1e5, "1/m", Range::nonNegative(),                      \
    "on (radius + margin) - distance of each collision sphere to each bar [m]")      \
  X(double, margin_m, 0.015, "m", Range::nonNegative(),                              \
    "clearance the optimizer keeps from the bars (the opening leaves 4 cm on each side)")
struct GateTermSettings {
  TALON_DECLARE_FIELDS(TALON_GATE_TERM_FIELDS)
  static const Schema<GateTermSettings>& schema();
};

/// The throw task's terms (scene task throw; unused by the others): at the release time t_g the
/// ball's ballistic flight from the end effector's position and velocity passes the basket's aim
/// (its centre, the ball's bottom at the rim), descending at least entry_angle_min_deg steep;
/// along the trajectory the platform, arm and gripper spheres clear of the basket.
#define TALON_THROW_TERM_FIELDS(X)                                                \
  X(double, landing_weight, 1e5, "1/m^2", Range::nonNegative(),                   \
    "on the horizontal distance of the ball's rim-plane crossing to the aim")     \
  X(double, entry_weight, 1e3, "s^2/m^2", Range::nonNegative(),                   \
    "on tan(entry angle min) |v_xy| - |v_z| at the rim plane, when positive")     \
  X(double, clearance_weight, 1e5, "1/m", Range::nonNegative(),                   \
    "on (radius + margin) - distance of each collision sphere to the basket [m]") \
  X(double, margin_m, 0.03, "m", Range::nonNegative(),                            \
    "clearance the optimizer keeps from the basket")
struct ThrowTermSettings {
  TALON_DECLARE_FIELDS(TALON_THROW_TERM_FIELDS)
  static const Schema<ThrowTermSettings>& schema();
};

/// L-BFGS parameters (LBFGSpp).
#define TALON_LBFGS_FIELDS(X)                                                                 \
  X(int, memory, 16, "", Range::closed(3, 64), "number of correction pairs")                  \
  X(int, max_iterations, 60, "", Range::atLeast(1),                                           \
    "tau_iter, the iteration limit of one call (plan, deployment, Online Evolution, labels, " \
    "evaluations)")                                                                           \
  X(int, offline_max_iterations, 400, "", Range::atLeast(1),                                  \
    "iteration limit of the offline dataset (heuristic -> optimizer, no time limit)")         \
  X(double, g_epsilon, 1e-5, "", Range::positive(),                                           \
    "converged when ||g|| <= g_epsilon * max(1, ||x||)")                                      \
  X(int, past, 3, "", Range::atLeast(0), "window of the relative-decrease test (0 = off)")    \
  X(double, delta, 1e-4, "", Range::nonNegative(),                                            \
    "converged when J fell by less than this (relative) over `past` iterations")              \
  X(int, max_linesearch, 60, "", Range::atLeast(1), "line-search trials per iteration")       \
  X(double, max_solve_s, 20.0, "s", Range::leftOpen(0.0, 3600.0),                             \
    "wall-time budget of one solve; when it runs out the best point is returned (status "     \
    "time_budget)")
struct LbfgsSettings {
  TALON_DECLARE_FIELDS(TALON_LBFGS_FIELDS)
  static const Schema<LbfgsSettings>& schema();
};

/// What tau_J bounds (calibration.test).
enum class PassTest {
  kObjective,  ///< J, the paper's reading
  kPenalties,  ///< the penalty part of J: J minus the jerk energy and rho T
};

/// The calibration of the pass test, written by `talon calibrate --write`. tau_J has no
/// default: a file without it is refused (every plan would pass).
#define TALON_CALIBRATION_FIELDS(X)                                                   \
  X(PassTest, test, PassTest::kObjective, "", Range::unchecked(),                     \
    "what tau_J bounds: objective (J) or penalties (J minus jerk energy and rho T)")  \
  X(double, tau_J, std::numeric_limits<double>::quiet_NaN(), "", Range::unchecked(),  \
    "a trajectory passes when its tested quantity <= tau_J; > 0, required")           \
  X(std::string, method, "", "", Range::unchecked(), "how tau_J was chosen")          \
  X(double, agreement_all_runs, 0.0, "", Range::closed(0.0, 1.0),                     \
    "agreement of (J <= tau_J) with the usable check over all calibration runs")      \
  X(double, agreement_heuristic_runs, 0.0, "", Range::closed(0.0, 1.0),               \
    "the same over the unperturbed heuristic runs")                                   \
  X(std::string, command, "", "", Range::unchecked(), "the command that produced it") \
  X(std::string, date, "", "", Range::unchecked(), "when (UTC)")
struct Calibration {
  TALON_DECLARE_FIELDS(TALON_CALIBRATION_FIELDS)
  static const Schema<Calibration>& schema();
  /// True when tau_J bounds the penalty part of J (test: penalties).
  bool penaltiesOnly() const { return test == PassTest::kPenalties; }
};

/// Everything that defines the numerical objective and the solver (config/optimizer.yaml).
#define TALON_OPTIMIZER_FIELDS(X)                                                                  \
  X(int, pieces, 6, "", Range::closed(2, 32), "M, MINCO pieces (M - 1 whole-body waypoints)")      \
  X(int, grasp_waypoint, 3, "", Range::atLeast(1),                                                 \
    "1-based grasp waypoint g, t_g = T_1 + ... + T_g, <= pieces - 1")                              \
  X(int, samples_per_piece, 16, "", Range::closed(2, 256), "N, penalty samples per piece")         \
  X(double, energy_weight, 1.0, "", Range::nonNegative(), "weight of the jerk energy")             \
  X(double, time_weight, 100.0, "1/s", Range::nonNegative(), "rho, weight of the total duration")  \
  X(double, hinge_smoothing, 1e-2, "", Range::positive(), "mu of the C^2 hinge [violation units]") \
  X(PenaltyWeights, weights, {}, "", Range::unchecked(), "sampled penalty weights")                \
  X(double, grasp_position_weight, 1e5, "1/m^2", Range::nonNegative(), "lambda_e")                 \
  X(double, grasp_velocity_weight, 1e3, "s^2/m^2", Range::nonNegative(), "lambda_v")               \
  X(double, grasp_orientation_weight, 30.0, "s^4/m^2", Range::nonNegative(), "lambda_o")           \
  X(ObjectiveLevel, objective_level, ObjectiveLevel::kJ3, "", Range::closed(0, 3),                 \
    "which progressive objective J^(0)..J^(3)")                                                    \
  X(double, arm_collision_radius_m, 0.05, "m", Range::nonNegative(),                               \
    "clearance radius around the arm midpoint")                                                    \
  X(double, pad_margin_m, 0.027, "m", Range::nonNegative(),                                        \
    "clearance the optimizer keeps between the open finger pads and the tables and obstacles "     \
    "(beyond the platform's tracking error on the approach, docs/DECISIONS.md)")                   \
  X(double, liftoff_margin_m, 0.02, "m", Range::nonNegative(),                                     \
    "after t_g the carried object's bottom clears the table tops by this ...")                     \
  X(double, liftoff_distance_m, 0.10, "m", Range::positive(),                                      \
    "... reached linearly over this horizontal travel of the grasp point from the grasp")          \
  X(double, object_tolerance_m, 0.005, "m", Range::nonNegative(),                                  \
    "extra depth into the object allowed beyond the grasp depth")                                  \
  X(double, duration_scale_s, 1.0, "s", Range::positive(), "T(0) of the duration map")             \
  X(double, max_duration_s, 60.0, "s", Range::leftOpen(0.0, 600.0),                                \
    "longest total duration accepted from an initial guess or a trajectory file")                  \
  X(double, max_waypoint_m, 1000.0, "m", Range::leftOpen(0.0, 1e6),                                \
    "largest |coordinate| of a waypoint accepted from an initial guess")                           \
  X(GateTermSettings, gate, {}, "", Range::unchecked(), "the gate task's terms")                   \
  X(ThrowTermSettings, basket, {}, "", Range::unchecked(), "the throw task's terms")               \
  X(LbfgsSettings, lbfgs, {}, "", Range::unchecked(), "solver parameters")                         \
  X(Calibration, calibration, {}, "", Range::unchecked(), "the pass test")
struct OptimizerSettings {
  TALON_DECLARE_FIELDS(TALON_OPTIMIZER_FIELDS)
  static const Schema<OptimizerSettings>& schema();

  /// The layout of z these settings define.
  traj::ZLayout layout() const { return traj::ZLayout(pieces, grasp_waypoint); }
  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};

/// The comment at the top of a written optimizer file.
inline constexpr const char* kOptimizerFileHeader =
    "Talon whole-body optimizer (eq:aerial_grasping_problem). Units are in the keys and the\n"
    "comments; weights multiply a C^2 hinge of each violation integrated over time.\n"
    "`talon config show optimizer` lists every field with its unit and range; the calibration\n"
    "section is written by `talon calibrate --write` (see docs/RESULTS.md).";
/// Loads and validates an optimizer file.
OptimizerSettings loadOptimizerSettings(const std::string& path);
/// Path of the default optimizer file (config/optimizer.yaml).
std::string defaultOptimizerPath();

}  // namespace talon::opt

template <>
struct talon::EnumNames<talon::opt::PassTest> {
  static constexpr const char* names[] = {"objective", "penalties"};
};
