#include "talon/deploy/deployed_planner.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "talon/core/error.h"
#include "talon/core/rng.h"

namespace talon::deploy {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::vector<VecX> fixedPerturbations(const DeploySettings& s, int dim) {
  Rng rng(s.perturbation_seed);
  std::vector<VecX> out;
  for (int k = 1; k < s.max_calls; ++k)
    out.push_back(s.perturbation_sigma * rng.normalVector(dim));
  return out;
}

std::vector<planner::PriorInitializer> deployCandidates(const planner::PriorInitializer& prior,
                                                        const DeploySettings& s) {
  std::vector<planner::PriorInitializer> out = {prior.withOffset(VecX(), "online")};
  int k = 0;
  for (const VecX& delta : fixedPerturbations(s, prior.prior().mlp().outputSize()))
    out.push_back(prior.withOffset(delta, fmt::format("online+delta{}", ++k)));
  return out;
}

DeployedPlanner::DeployedPlanner(const planner::Pipeline& pipeline,
                                 const planner::PriorInitializer& prior,
                                 std::optional<critic::Critic> critic,
                                 const critic::ScoreSettings& score, const DeploySettings& settings)
    : pipeline_(pipeline),
      candidates_(deployCandidates(prior, settings)),
      critic_(std::move(critic)),
      score_(score),
      settings_(settings),
      tau_(critic_ ? critic_->threshold(score) : std::numeric_limits<double>::quiet_NaN()) {
  settings_.validate();
  if (!critic_) return;
  features_.emplace(critic_->features(), pipeline.layout(), pipeline.robot(), pipeline.scene());
  if (critic_->inputSize() != features_->size())
    throw InputError(fmt::format("critic takes {} features, this planner's layout gives {}",
                                 critic_->inputSize(), features_->size()));
}

const critic::Critic& DeployedPlanner::critic() const {
  if (!critic_) throw InputError("this deployed planner has no critic (it accepts on J <= tau_J)");
  return *critic_;
}

critic::CriticEvaluation DeployedPlanner::judge(const scene::Condition& condition, const VecX& z,
                                                VecX* features, bool gradient) const {
  const critic::Critic& c = critic();
  traj::MincoS3 minco;
  pipeline_.model().buildTrajectory(condition, z, &minco);
  return critic::judgeTrajectory(c, score_, *features_, condition, z, &minco, gradient, features);
}

DeployResult DeployedPlanner::plan(const scene::Condition& condition, opt::Workspace& workspace,
                                   const DeployOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  DeployResult result;
  result.tau = tau_;
  result.heads = critic_ ? critic_->heads() : critic::headNames(pipeline_.scene().task);
  for (int call = 0; call < maxCalls(); ++call) {
    Attempt a;
    a.call = call;
    const planner::InitResult init = candidates_[call].initialize(condition);
    if (call == 0) result.timings.prior_ms = init.init_ms;
    a.plan = pipeline_.planFrom(condition, init, workspace, {options.inspect});
    result.timings.solve_ms += a.plan.timings.solve_ms;
    if (!a.plan.planned()) {
      a.rejection = "not planned: " + a.plan.init.message;
    } else {
      if (critic_) {
        const auto tc = std::chrono::steady_clock::now();
        a.critic = judge(condition, a.plan.optimization.z, &a.features);
        a.critic_ms = msSince(tc);
        result.timings.critic_ms += a.critic_ms;
      }
      if (!a.plan.passed())
        a.rejection = fmt::format("J = {:.1f} above tau_J", a.plan.optimization.objective);
      else if (critic_ && !(a.critic.score >= tau_))
        a.rejection =
            fmt::format("score {:.3f} below tau_EAC {:.3f} (p_complete {:.2f})", a.critic.score,
                        tau_, a.critic.probability(critic::Head::kComplete));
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

planner::PlanResult DeployedPlanner::delivered(const DeployResult& r) const {
  if (r.attempts.empty()) return {};
  planner::PlanResult plan = (r.ok() ? r.chosen() : r.attempts.back()).plan;
  if (!plan.planned()) return plan;
  plan.report = opt::inspect(pipeline_.model(), plan.condition, plan.optimization.z, 1e-3);
  plan.inspected = true;
  return plan;
}

std::string deploymentSummary(const DeployResult& r, const planner::PlanResult& delivered) {
  std::string text;
  for (const Attempt& a : r.attempts)
    text += fmt::format(
        "call {} ({}): {}\n", a.call, a.plan.init.method,
        !a.accepted ? "rejected: " + a.rejection
        : std::isnan(r.tau)
            ? fmt::format("accepted, J {:.1f} <= tau_J (no critic)", a.plan.optimization.objective)
            : fmt::format("accepted, J {:.1f}, score {:.3f} >= tau_EAC {:.3f}, p_complete {:.2f}",
                          a.plan.optimization.objective, a.critic.score, r.tau,
                          a.critic.probability(critic::Head::kComplete)));
  return text + fmt::format(
                    "{} after {} call(s); prior {:.3f} ms, optimizer {:.2f} ms, critic {:.3f} ms, "
                    "total {:.2f} ms; usable {}",
                    r.ok() ? "accepted" : "NOT accepted", r.calls(), r.timings.prior_ms,
                    r.timings.solve_ms, r.timings.critic_ms, r.timings.total_ms,
                    delivered.usable() ? "yes" : "no");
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
      if (!std::isnan(r.tau)) {  // judged by the critic
        j["score"] = a.critic.score;
        for (int h = 0; h < critic::kHeads; ++h)
          j["p_conservative"][r.heads[h]] = a.critic.probability(static_cast<critic::Head>(h));
      }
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

}  // namespace talon::deploy
