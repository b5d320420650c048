#include "talon/opt/optimizer.h"

#include <fmt/format.h>

#include <LBFGS.h>

#include "talon/opt/terms.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace talon::opt {

const char* statusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kIterationLimit:
      return "iteration_limit";
    case SolveStatus::kLineSearchFailure:
      return "line_search_failure";
    case SolveStatus::kNonFinite:
      return "non_finite";
    case SolveStatus::kInvalidInput:
      return "invalid_input";
    case SolveStatus::kTimeBudget:
      return "time_budget";
    case SolveStatus::kNotOptimized:
      return "not_optimized";
  }
  return "?";
}

bool passes(const OptimizerSettings& settings, double objective, double penalty_objective) {
  const double j = settings.calibration.penaltiesOnly() ? penalty_objective : objective;
  return std::isfinite(objective) && std::isfinite(j) && j <= settings.calibration.tau_J;
}

GraspErrors graspErrors(const ProblemModel& model, const GraspState& g) {
  GraspErrors e;
  for (const auto& term : model.graspTerms()) {
    switch (term->category()) {
      case Term::kGraspPosition:
      case Term::kGatePosition:
      case Term::kThrowLanding:
        e.position_m = term->measure(g);
        break;
      case Term::kGraspVelocity:
        e.velocity_m_s = term->measure(g);
        break;
      case Term::kGraspOrientation:
      case Term::kGateOrientation:
        e.thrust_direction_deg = term->measure(g);
        break;
      default:
        break;
    }
  }
  return e;
}

GraspErrors graspErrors(const ProblemModel& model, const scene::Condition& condition, const VecX& z,
                        double* grasp_time_s) {
  traj::MincoS3 minco;
  model.buildTrajectory(condition, z, &minco);
  const GraspState g = model.graspState(minco, condition);
  if (grasp_time_s != nullptr) *grasp_time_s = g.grasp_time_s;
  return graspErrors(model, g);
}

std::string guessProblem(const OptimizerSettings& settings, const VecX& z) {
  const traj::ZLayout layout = settings.layout();
  if (z.size() != layout.size())
    return fmt::format("z has {} entries, the optimizer needs {} ({} pieces)", z.size(),
                       layout.size(), layout.pieces());
  if (!z.allFinite()) return "z has non-finite entries";
  const VecX waypoints = z.head(layout.waypointEntries());
  if (waypoints.size() > 0 && waypoints.cwiseAbs().maxCoeff() > settings.max_waypoint_m)
    return fmt::format("a waypoint coordinate is {:.3g} m, beyond max_waypoint_m {} m",
                       waypoints.cwiseAbs().maxCoeff(), settings.max_waypoint_m);
  const VecX durations = z.tail(layout.pieces());
  if (durations.minCoeff() < kMinPieceDuration)
    return fmt::format("a piece duration is {:.3g} s, below the minimum {} s", durations.minCoeff(),
                       kMinPieceDuration);
  if (durations.sum() > settings.max_duration_s)
    return fmt::format("the total duration is {:.4g} s, beyond max_duration_s {} s",
                       durations.sum(), settings.max_duration_s);
  return "";
}

namespace {
/// Thrown out of the objective when the wall-time budget runs out.
struct BudgetExhausted {};

/// The objective as LBFGSpp sees it; keeps the best point evaluated.
struct Objective {
  const ProblemModel* model = nullptr;
  const scene::Condition* condition = nullptr;
  Workspace* ws = nullptr;
  std::chrono::steady_clock::time_point deadline;
  int evaluations = 0;
  int improvements = 0;
  double best_f = std::numeric_limits<double>::infinity();
  VecX best_x;
  bool non_finite = false;

  double operator()(const VecX& x, VecX& grad) {
    if (std::chrono::steady_clock::now() > deadline) throw BudgetExhausted{};
    ++evaluations;
    const double f = model->evaluate(*condition, x, &grad, *ws);
    if (!std::isfinite(f) || !grad.allFinite()) {
      non_finite = true;
      grad.setZero();
      return std::numeric_limits<double>::infinity();
    }
    if (f < best_f) {
      best_f = f;
      best_x = x;
      ++improvements;
    }
    return f;
  }
};
}  // namespace

namespace {
// A guess that cannot start an optimization: kInvalidInput with the reason (true), else false.
bool refuseGuess(const ProblemModel& model, const VecX& z0, OptimizationResult* result) {
  result->z = z0;
  const std::string problem_text = guessProblem(model.settings(), z0);
  if (problem_text.empty()) return false;
  result->status = SolveStatus::kInvalidInput;
  result->message = "unusable initial guess: " + problem_text;
  result->objective = std::numeric_limits<double>::infinity();
  result->penalty_objective = std::numeric_limits<double>::infinity();
  return true;
}

// The objective, its terms, the grasp errors and the pass test at the variables @p x (the
// optimizer's result or the guess as given), into @p result.
void evaluateAt(const ProblemModel& model, const scene::Condition& condition, const VecX& x,
                Workspace& ws, OptimizationResult* result) {
  result->objective = model.evaluate(condition, x, nullptr, ws);
  if (!std::isfinite(result->objective)) result->status = SolveStatus::kNonFinite;
  result->terms = ws.terms();
  result->z = model.zFromVariables(x);
  result->grasp = graspErrors(model, condition, result->z, &result->grasp_time_s);
  result->penalty_objective = result->objective - result->terms[static_cast<int>(Term::kEnergy)] -
                              result->terms[static_cast<int>(Term::kTime)];
  if (model.graspCost() != nullptr) {
    // A learned grasp cost: the pass test bounds the generic requirements the two formulations
    // share (`eq:eac_grasping_cost` keeps every term but the prescribed grasp terms), i.e. the
    // penalties without the learned and support terms.
    const double learned = result->terms[static_cast<int>(Term::kGraspLearned)] +
                           result->terms[static_cast<int>(Term::kSupport)];
    result->penalty_objective -= learned;
    result->passed =
        passes(model.settings(), result->objective - learned, result->penalty_objective);
  } else {
    result->passed = passes(model.settings(), result->objective, result->penalty_objective);
  }
}
}  // namespace

OptimizationResult evaluateGuess(const ProblemModel& model, const scene::Condition& condition,
                                 const VecX& z0, Workspace& ws) {
  const auto start = std::chrono::steady_clock::now();
  OptimizationResult result;
  if (refuseGuess(model, z0, &result)) return result;
  result.status = SolveStatus::kNotOptimized;
  result.message = "the initialization as given (not optimized)";
  evaluateAt(model, condition, model.variablesFromZ(z0), ws, &result);
  // Exactly the given z (the variables' duration map need not round-trip to the last bit); the
  // grasp errors and t_g of that z.
  result.z = z0;
  result.grasp = graspErrors(model, condition, result.z, &result.grasp_time_s);
  result.evaluations = 1;
  result.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

OptimizationResult optimize(const ProblemModel& model, const scene::Condition& condition,
                            const VecX& z0, Workspace& ws) {
  const auto start = std::chrono::steady_clock::now();
  OptimizationResult result;
  if (refuseGuess(model, z0, &result)) return result;
  const LbfgsSettings& ls = model.settings().lbfgs;
  LBFGSpp::LBFGSParam<double> param;
  param.m = ls.memory;
  param.epsilon = 0.0;
  param.epsilon_rel = ls.g_epsilon;
  param.past = ls.past;
  param.delta = ls.delta;
  param.max_iterations = ls.max_iterations;
  param.max_linesearch = ls.max_linesearch;
  param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
  LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBacktracking> solver(param);

  Objective objective;
  objective.model = &model;
  objective.condition = &condition;
  objective.ws = &ws;
  objective.deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(ls.max_solve_s));
  VecX x = model.variablesFromZ(z0);
  double fx = 0.0;
  try {
    result.iterations = solver.minimize(objective, x, fx);
    result.status = result.iterations >= ls.max_iterations ? SolveStatus::kIterationLimit
                                                           : SolveStatus::kConverged;
  } catch (const BudgetExhausted&) {
    result.status = SolveStatus::kTimeBudget;
    result.message = fmt::format("the wall-time budget of {} s ran out", ls.max_solve_s);
    result.iterations = std::max(1, objective.improvements - 1);
  } catch (const std::exception& e) {
    // LBFGSpp reports line-search trouble by exceptions; the best point seen is kept.
    result.status =
        objective.non_finite ? SolveStatus::kNonFinite : SolveStatus::kLineSearchFailure;
    result.message = e.what();
    result.iterations = std::max(1, objective.improvements - 1);
  }
  if (objective.best_x.size() == x.size() && objective.best_f <= fx) x = objective.best_x;
  if (objective.non_finite && result.status == SolveStatus::kConverged)
    result.status = SolveStatus::kNonFinite;

  evaluateAt(model, condition, x, ws, &result);
  result.evaluations = objective.evaluations + 1;
  result.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace talon::opt
