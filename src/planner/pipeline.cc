#include "talon/planner/pipeline.h"

#include <fmt/format.h>

#include <chrono>

namespace talon::planner {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Pipeline::Pipeline(robot::RobotParams robot, scene::Scene scene, opt::OptimizerSettings optimizer,
                   init::HeuristicSettings heuristic)
    : model_(robot, scene, optimizer), heuristic_(std::move(heuristic)) {
  heuristic_.validate();
}

Pipeline Pipeline::load(const PlannerFiles& files) {
  const auto t0 = std::chrono::steady_clock::now();
  Pipeline p(robot::loadRobotParams(files.robot), scene::loadScene(files.scene),
             opt::loadOptimizerSettings(files.optimizer),
             init::loadHeuristicSettings(files.heuristic));
  p.load_ms_ = msSince(t0);
  return p;
}

Pipeline Pipeline::withGraspCost(std::shared_ptr<const opt::GraspCost> cost) const {
  Pipeline p = *this;
  p.model_ = model_.withGraspCost(std::move(cost));
  return p;
}

Pipeline Pipeline::withIterationLimit(int max_iterations) const {
  Pipeline p = *this;
  p.model_ = model_.withIterationLimit(max_iterations);
  return p;
}

PlanResult Pipeline::plan(const scene::Condition& condition, const Initializer& init,
                          opt::Workspace& workspace, Rng* rng, const PlanOptions& options) const {
  return planFrom(condition, init.initialize(condition, rng), workspace, options);
}

PlanResult Pipeline::plan(const scene::Condition& condition, const Initializer& init, Rng* rng,
                          const PlanOptions& options) const {
  opt::Workspace workspace = makeWorkspace();
  return plan(condition, init, workspace, rng, options);
}

PlanResult Pipeline::planFrom(const scene::Condition& condition, const InitResult& guess,
                              opt::Workspace& workspace, const PlanOptions& options) const {
  PlanResult r;
  r.condition = condition;
  const opt::Endpoints ends = model_.endpoints(condition);
  r.start_W = ends.start_W;
  r.end_W = ends.end_W;
  r.init = guess;
  r.timings.init_ms = guess.init_ms;
  if (!guess.ok) return r;
  // The same endpoint rule for every initializer (the heuristic also checks it itself).
  const std::string bad = conditionProblem(condition);
  if (!bad.empty()) {
    r.init.ok = false;
    r.init.message = bad;
    return r;
  }
  r.optimization = options.optimize ? opt::optimize(model_, condition, guess.z, workspace)
                                    : opt::evaluateGuess(model_, condition, guess.z, workspace);
  r.timings.solve_ms = r.optimization.solve_ms;
  if (options.inspect) {
    const auto t0 = std::chrono::steady_clock::now();
    r.report = opt::inspect(model_, condition, r.optimization.z, options.inspect_dt_s);
    r.inspected = true;
    r.timings.inspect_ms = msSince(t0);
  }
  return r;
}

std::unique_ptr<Initializer> Pipeline::heuristic() const {
  return std::make_unique<HeuristicInitializer>(robot(), scene(), heuristic_, layout());
}

std::unique_ptr<PriorInitializer> Pipeline::prior(const std::string& path,
                                                  const std::string& name) const {
  return std::make_unique<PriorInitializer>(path, layout(), scene().conditionSize(), name);
}

std::unique_ptr<Initializer> Pipeline::fromFile(const std::string& path) const {
  return std::make_unique<FileInitializer>(path, layout());
}

std::unique_ptr<Initializer> Pipeline::initializer(const std::string& which,
                                                   const std::string& prior_path) const {
  if (which == "heuristic") return heuristic();
  if (which == "prior") return prior(prior_path);
  return fromFile(which);
}

std::string Pipeline::conditionProblem(const scene::Condition& c) const {
  const VecX v = c.vector();
  if (!v.allFinite()) return "the condition has non-finite entries";
  const double largest = v.head<6>().cwiseAbs().maxCoeff();
  if (largest > optimizer().max_waypoint_m)
    return fmt::format("a condition coordinate is {:.3g} m, beyond max_waypoint_m {} m", largest,
                       optimizer().max_waypoint_m);
  const double margin = robot().limits.collision_margin_m;
  if (const std::string why =
          scene().taskConditionProblem(c, robot().platform.collision_radius_m + margin);
      !why.empty())
    return why;
  const scene::ConditionSampler sampler = conditionSampler();
  if (sampler.collides(c.start_local_m))
    return "the start is inside an obstacle or too close to the ground or the table (platform "
           "radius + margin)";
  if (sampler.collides(c.end_local_m))
    return "the end is inside an obstacle or too close to the ground or the table (platform "
           "radius + margin)";
  return "";
}

scene::Condition Pipeline::condition(const Vec3& start_W, const Vec3& end_W) const {
  return scene::Condition::of(scene().worldToLocal(start_W), scene().worldToLocal(end_W));
}

scene::ConditionSampler Pipeline::conditionSampler() const {
  const robot::RobotParams& r = robot();
  const double margin = r.limits.collision_margin_m;
  return scene::ConditionSampler(scene(), r.platform.collision_radius_m + margin,
                                 r.platform.p_B_D_m + r.delta.home_D_m,
                                 r.delta.fingertip_below_grasp_m + margin);
}

scene::Condition Pipeline::sampleCondition(std::uint64_t seed, std::uint64_t index,
                                           int* rejected) const {
  return conditionSampler().sample(seed, index, rejected);
}

std::string planSummary(const PlanResult& plan, const opt::Calibration& cal) {
  const opt::OptimizationResult& r = plan.optimization;
  std::string text = fmt::format(
      "status {}  J {:.2f} ({}tau_J {:.4g}, {})  usable {}{}\n"
      "errors at t_g: position {:.2f} mm, velocity {:.3f} m/s, thrust direction {:.2f} deg at t_g "
      "{:.3f} s (the task's terms at t_g)\n"
      "{} iterations, {} evaluations; init {:.2f} ms, solve {:.2f} ms, inspect {:.2f} ms; "
      "duration {:.2f} s",
      opt::statusName(r.status), r.objective,
      cal.penaltiesOnly() ? fmt::format("penalty part {:.2f} vs ", r.penalty_objective) : "",
      cal.tau_J, r.passed ? "passed" : "not passed", plan.usable() ? "yes" : "no",
      plan.usable() ? "" : " (" + plan.report.failure + ")", 1e3 * r.grasp.position_m,
      r.grasp.velocity_m_s, r.grasp.thrust_direction_deg, r.grasp_time_s, r.iterations,
      r.evaluations, plan.timings.init_ms, plan.timings.solve_ms, plan.timings.inspect_ms,
      plan.report.duration_s);
  const double learned = r.terms[static_cast<int>(opt::Term::kGraspLearned)];
  const double support = r.terms[static_cast<int>(opt::Term::kSupport)];
  if (learned != 0.0 || support != 0.0)
    text += fmt::format(
        "\ngrasp cost eac: lambda_EAC E_EAC {:.3f}, support {:.3f} (the pass test bounds the "
        "generic penalties)",
        learned, support);
  return text;
}

void refuseUnoptimizable(const PlanResult& plan) {
  if (plan.planned() && plan.optimization.status == opt::SolveStatus::kInvalidInput)
    throw InputError("the initialization cannot be optimized: " + plan.optimization.message);
}

}  // namespace talon::planner
