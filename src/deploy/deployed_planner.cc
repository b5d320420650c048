#include "talon/deploy/deployed_planner.h"

#include <fmt/format.h>

#include <chrono>

#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/critic/grasp_cost.h"

namespace talon::deploy {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::vector<VecX> fixedPerturbations(const critic::DeploySettings& s, int dim) {
  Rng rng(s.perturbation_seed);
  std::vector<VecX> out;
  for (int k = 1; k < s.max_calls; ++k)
    out.push_back(s.perturbation_sigma * rng.normalVector(dim));
  return out;
}

DeployInitializer::DeployInitializer(learn::TrajectoryPrior prior, const critic::DeploySettings& s,
                                     const traj::ZLayout& layout)
    : prior_(std::move(prior)), perturbations_(fixedPerturbations(s, layout.size())) {
  if (prior_.mlp().outputSize() != layout.size())
    throw InputError(fmt::format("prior predicts {} entries, this planner's layout has {}",
                                 prior_.mlp().outputSize(), layout.size()));
}

DeployedPlanner::DeployedPlanner(const planner::Pipeline& pipeline, learn::TrajectoryPrior prior,
                                 critic::Critic critic, const critic::CriticSettings& settings)
    : pipeline_(pipeline),
      inits_(std::move(prior), settings.deploy, pipeline.layout()),
      critic_(std::move(critic)),
      settings_(settings),
      features_(critic_.features(), pipeline.layout(), pipeline.robot(), pipeline.scene()),
      tau_(critic_.threshold(settings.score)) {
  settings_.validate();
  if (critic_.inputSize() != features_.size())
    throw InputError(fmt::format("critic takes {} features, this planner's layout gives {}",
                                 critic_.inputSize(), features_.size()));
}

DeployedPlanner DeployedPlanner::load(const planner::Pipeline& pipeline,
                                      const std::string& prior_path, const std::string& critic_path,
                                      const std::string& settings_path) {
  return DeployedPlanner(pipeline, learn::TrajectoryPrior::load(prior_path),
                         critic::Critic::load(critic_path),
                         critic::loadCriticSettings(settings_path));
}

planner::InitResult DeployInitializer::initialization(const scene::Condition& condition,
                                                      int call) const {
  TALON_DEMAND(call >= 0 && call < calls(), "DeployInitializer: call out of range");
  const auto t0 = std::chrono::steady_clock::now();
  planner::InitResult r;
  r.method = call == 0 ? "online" : fmt::format("online+delta{}", call);
  r.u_hat = prior_.predictNormalized(condition.vector());
  if (call > 0) r.u_hat += perturbations_[call - 1];
  r.z = prior_.normalization().denormalizeZ(r.u_hat);
  r.ok = r.z.allFinite();
  if (!r.ok) r.message = "the prior predicted non-finite values";
  r.init_ms = msSince(t0);
  return r;
}

critic::CriticEvaluation DeployedPlanner::judge(const scene::Condition& condition, const VecX& z,
                                                VecX* features, bool gradient) const {
  traj::MincoS3 minco;
  pipeline_.model().buildTrajectory(condition, z, &minco);
  const VecX psi = features_.compute(condition, z, &minco);
  if (features != nullptr) *features = psi;
  return critic_.evaluate(psi, settings_.score, gradient);
}

DeployResult DeployedPlanner::plan(const scene::Condition& condition, opt::Workspace& workspace,
                                   const DeployOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  DeployResult result;
  result.tau = tau_;
  for (int call = 0; call < maxCalls(); ++call) {
    Attempt a;
    a.call = call;
    const planner::InitResult init = initialization(condition, call);
    if (call == 0) result.timings.prior_ms = init.init_ms;
    try {
      a.plan = pipeline_.planFrom(condition, init, workspace, {options.inspect});
    } catch (const InputError& e) {  // a perturbed guess the optimizer refuses
      a.plan.condition = condition;
      a.plan.init = init;
      a.plan.init.ok = false;
      a.plan.init.message = e.what();
    }
    result.timings.solve_ms += a.plan.timings.solve_ms;
    if (!a.plan.planned()) {
      a.rejection = "not planned: " + a.plan.init.message;
    } else {
      const auto tc = std::chrono::steady_clock::now();
      a.critic = judge(condition, a.plan.optimization.z, &a.features);
      a.critic_ms = msSince(tc);
      result.timings.critic_ms += a.critic_ms;
      if (!a.plan.passed())
        a.rejection = fmt::format("J = {:.1f} above tau_J", a.plan.optimization.objective);
      else if (!(a.critic.score >= tau_))
        a.rejection = fmt::format("score {:.3f} below tau_EAC {:.3f} (p_complete {:.2f})",
                                  a.critic.score, tau_, a.critic.probability(2));
      else
        a.accepted = true;
    }
    result.attempts.push_back(std::move(a));
    if (result.attempts.back().accepted && result.accepted < 0) {
      result.accepted = call;
      if (!options.all_calls) break;
    }
  }
  result.timings.total_ms = msSince(t0);
  return result;
}

nlohmann::ordered_json deploymentJson(const DeployResult& r) {
  nlohmann::ordered_json attempts = nlohmann::ordered_json::array();
  for (const Attempt& a : r.attempts) {
    nlohmann::ordered_json j = {{"call", a.call},
                                {"init", a.plan.init.method},
                                {"planned", a.plan.planned()},
                                {"accepted", a.accepted},
                                {"rejection", a.rejection}};
    if (a.plan.planned()) {
      j["objective"] = a.plan.optimization.objective;
      j["passed"] = a.plan.passed();
      j["iterations"] = a.plan.optimization.iterations;
      j["score"] = a.critic.score;
      j["p_conservative"] = {{"contact", a.critic.probability(0)},
                             {"lift", a.critic.probability(1)},
                             {"complete", a.critic.probability(2)}};
      j["solve_ms"] = a.plan.timings.solve_ms;
      j["critic_ms"] = a.critic_ms;
    }
    attempts.push_back(j);
  }
  return {{"accepted", r.ok()},
          {"accepted_call", r.accepted},
          {"calls", r.calls()},
          {"tau_eac", r.tau},
          {"timings_ms",
           {{"prior", r.timings.prior_ms},
            {"solve", r.timings.solve_ms},
            {"critic", r.timings.critic_ms},
            {"total", r.timings.total_ms}}},
          {"attempts", attempts}};
}

planner::PlanResult DeployedPlanner::delivered(const DeployResult& r) const {
  if (r.attempts.empty()) throw InputError("the deployed planner made no attempt");
  const Attempt& shown = r.ok() ? r.chosen() : r.attempts.back();
  if (!shown.plan.planned()) throw InputError("no attempt could be planned: " + shown.rejection);
  planner::PlanResult plan = shown.plan;
  plan.report = opt::inspect(pipeline_.model(), plan.condition, plan.optimization.z, 1e-3);
  plan.inspected = true;
  return plan;
}

planner::Pipeline withGraspCost(const planner::Pipeline& pipeline, const std::string& grasp_cost,
                                const std::string& critic_path, const std::string& settings_path) {
  if (critic::parseGraspCost(grasp_cost) == critic::GraspCostKind::kPvo) return pipeline;
  return pipeline.withGraspCost(critic::loadEacGraspCost(
      critic_path, settings_path, pipeline.layout(), pipeline.robot(), pipeline.scene()));
}

}  // namespace talon::deploy
