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
    : robot_(std::move(robot)),
      scene_(std::move(scene)),
      optimizer_(std::move(optimizer)),
      heuristic_(std::move(heuristic)) {
  robot_.validate();
  optimizer_.validate();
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

opt::WholeBodyProblem Pipeline::makeWorkspace() const {
  return opt::WholeBodyProblem(robot_, scene_, optimizer_);
}

PlanResult Pipeline::plan(const scene::Condition& condition, const Initializer& init,
                          opt::WholeBodyProblem& workspace, Rng* rng,
                          const PlanOptions& options) const {
  return planFrom(condition, init.initialize(condition, rng), workspace, options);
}

PlanResult Pipeline::plan(const scene::Condition& condition, const Initializer& init, Rng* rng,
                          const PlanOptions& options) const {
  opt::WholeBodyProblem workspace = makeWorkspace();
  return plan(condition, init, workspace, rng, options);
}

PlanResult Pipeline::planFrom(const scene::Condition& condition, const InitResult& guess,
                              opt::WholeBodyProblem& workspace, const PlanOptions& options) const {
  PlanResult r;
  r.condition = condition;
  r.start_W = scene_.localToWorld(condition.start_local_m);
  r.end_W = scene_.localToWorld(condition.end_local_m);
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
  workspace.setCondition(condition);
  r.optimization = opt::optimize(workspace, guess.z);
  r.timings.solve_ms = r.optimization.solve_ms;
  if (options.inspect) {
    const auto t0 = std::chrono::steady_clock::now();
    r.report = opt::inspect(workspace, r.optimization.z, options.inspect_dt_s);
    r.inspected = true;
    r.timings.inspect_ms = msSince(t0);
  }
  return r;
}

std::unique_ptr<Initializer> Pipeline::heuristic() const {
  return std::make_unique<HeuristicInitializer>(robot_, scene_, heuristic_, layout());
}

std::unique_ptr<PriorInitializer> Pipeline::prior(const std::string& path,
                                                  const std::string& name) const {
  return std::make_unique<PriorInitializer>(path, layout(), name);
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
  const Vec6 v = c.vector();
  if (!v.allFinite()) return "the condition has non-finite entries";
  if (v.cwiseAbs().maxCoeff() > optimizer_.max_waypoint_m)
    return fmt::format("a condition coordinate is {:.3g} m, beyond max_waypoint_m {} m",
                       v.cwiseAbs().maxCoeff(), optimizer_.max_waypoint_m);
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
  return {scene_.worldToLocal(start_W), scene_.worldToLocal(end_W)};
}

scene::ConditionSampler Pipeline::conditionSampler() const {
  const double margin = robot_.limits.collision_margin_m;
  return scene::ConditionSampler(scene_, robot_.platform.collision_radius_m + margin,
                                 robot_.platform.p_B_D_m + robot_.delta.home_D_m,
                                 robot_.delta.fingertip_below_grasp_m + margin);
}

scene::Condition Pipeline::sampleCondition(std::uint64_t seed, std::uint64_t index,
                                           int* rejected) const {
  return conditionSampler().sample(seed, index, rejected);
}

void refuseUnoptimizable(const PlanResult& plan) {
  if (plan.planned() && plan.optimization.status == opt::SolveStatus::kInvalidInput)
    throw InputError("the initialization cannot be optimized: " + plan.optimization.message);
}

}  // namespace talon::planner
