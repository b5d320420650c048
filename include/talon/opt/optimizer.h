/// @file
/// The L-BFGS driver (LBFGSpp, backtracking line search with the Wolfe conditions) and the result
/// of one optimization. Expected outcomes (iteration limit, line-search failure, non-finite values)
/// are statuses, never exceptions.
#pragma once

#include <string>

#include "talon/opt/problem.h"

namespace talon::opt {

/// How an optimization ended.
enum class SolveStatus {
  kConverged,          ///< gradient or relative-decrease test met
  kIterationLimit,     ///< stopped at the iteration limit
  kLineSearchFailure,  ///< the line search could not make progress (best point kept)
  kNonFinite,          ///< the objective or gradient became non-finite
  kInvalidInput,       ///< the initial guess was unusable (see guessProblem)
  kTimeBudget,         ///< the wall-time budget lbfgs.max_solve_s ran out (best point kept)
  kNotOptimized,       ///< the guess as given, evaluated without iterating (evaluateGuess)
};
/// Snake-case name of a status.
const char* statusName(SolveStatus status);

/// Shortest piece duration accepted from a guess [s]: shorter pieces make the MINCO system
/// numerically singular (its entries scale with T^-5).
inline constexpr double kMinPieceDuration = 1e-3;

/// Why @p z cannot start an optimization with @p settings ("" when it can): wrong size,
/// non-finite entries, |waypoint coordinate| > max_waypoint_m, a piece shorter than
/// kMinPieceDuration, or a total duration > max_duration_s.
std::string guessProblem(const OptimizerSettings& settings, const VecX& z);

/// The task's errors at t_g, the measures of its terms at t_g by kind (0 for a kind the task
/// does not require). The grasp: end-effector position and velocity, thrust direction; the
/// gate: the platform's crossing position and the thrust axis against the gate's short axis.
struct GraspErrors {
  double position_m = 0.0;            ///< ||p_e(t_g) - p_des|| (gate: ||p_b(t_g) - p_cross||) [m]
  double velocity_m_s = 0.0;          ///< ||v_e(t_g) - v_des|| [m/s]
  double thrust_direction_deg = 0.0;  ///< angle between z_B(t_g) and o_des (gate: z_G) [deg]
};

/// The result of one optimization.
struct OptimizationResult {
  VecX z;                  ///< optimized z (traj::ZLayout of the settings)
  double objective = 0.0;  ///< J(z*)
  /// J(z*) minus its flight-effort part (jerk energy and rho T): the penalties and grasp terms.
  /// Under a learned grasp cost: the generic penalties only (without the learned and support
  /// terms), the requirements both grasp formulations share.
  double penalty_objective = 0.0;
  TermValues terms{};                               ///< per-term breakdown of J(z*)
  GraspErrors grasp;                                ///< grasp errors at t_g
  double grasp_time_s = 0.0;                        ///< t_g [s]
  int iterations = 0;                               ///< L-BFGS iterations
  int evaluations = 0;                              ///< objective evaluations
  double solve_ms = 0.0;                            ///< wall time [ms]
  SolveStatus status = SolveStatus::kInvalidInput;  ///< how it ended
  std::string message;                              ///< detail for non-converged statuses
  bool passed = false;  ///< the pass test: J (or its penalty part) <= tau_J
};

/// Optimizes @p model for @p condition from the initial guess @p z0 (waypoints, durations [s])
/// in @p ws (one workspace per thread).
OptimizationResult optimize(const ProblemModel& model, const scene::Condition& condition,
                            const VecX& z0, Workspace& ws);

/// The result of the guess @p z0 as it is, without optimizing: objective, terms, grasp errors
/// and pass test at z0, status kNotOptimized, 0 iterations, z = z0 exactly (`talon plan --init
/// FILE --no-optimize`: a user's edited trajectory, flown as given). A z0 that guessProblem
/// refuses gives kInvalidInput as in optimize().
OptimizationResult evaluateGuess(const ProblemModel& model, const scene::Condition& condition,
                                 const VecX& z0, Workspace& ws);

/// The pass test of @p settings: (J or its penalty part) <= tau_J.
bool passes(const OptimizerSettings& settings, double objective, double penalty_objective);

/// The grasp errors of a grasp state (the grasp terms' measures, terms.h).
GraspErrors graspErrors(const ProblemModel& model, const GraspState& g);
/// The grasp errors of the trajectory of (@p condition, @p z); its t_g goes to @p grasp_time_s.
GraspErrors graspErrors(const ProblemModel& model, const scene::Condition& condition, const VecX& z,
                        double* grasp_time_s = nullptr);

}  // namespace talon::opt
