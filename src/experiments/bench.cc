#include "talon/experiments/bench.h"

#include <algorithm>
#include <cmath>

#include "talon/deploy/replanner.h"

#include "talon/core/error.h"
#include "talon/core/statistics.h"
#include "talon/planner/batch.h"

namespace talon::experiments {

nlohmann::ordered_json benchPlanJson(const deploy::Session& session, const deploy::InitSpec& init,
                                     int conditions, std::uint64_t seed, bool runs,
                                     const std::function<void(int, int)>& progress) {
  if (conditions < 1) throw InputError("--conditions must be >= 1");
  const planner::Pipeline& pipeline = session.pipeline();
  const std::unique_ptr<planner::Initializer> initializer = session.initializer(init);
  const std::vector<planner::PlanResult> plans =
      planner::planConditions(pipeline, *initializer, seed, conditions, 1, {}, progress);
  nlohmann::ordered_json out = planner::summaryJson(planner::summarize(plans));
  out["seed"] = seed;
  out["init"] = initializer->name();
  out["tau_J"] = pipeline.optimizer().calibration.tau_J;
  if (runs) out["runs"] = planner::runsJson(plans);
  return out;
}

nlohmann::ordered_json benchDeployJson(const deploy::Session& session, int conditions,
                                       std::uint64_t seed,
                                       const std::function<void(int, int)>& progress) {
  if (conditions < 1) throw InputError("--conditions must be >= 1");
  const deploy::DeployedPlanner& planner = session.deployed();
  opt::Workspace ws = session.pipeline().makeWorkspace();
  std::vector<double> total, solve, critic_ms, prior;
  int calls = 0, accepted = 0;
  for (int k = 0; k < conditions; ++k) {
    const deploy::DeployResult r = planner.plan(session.pipeline().sampleCondition(seed, k), ws);
    total.push_back(r.timings.total_ms);
    solve.push_back(r.timings.solve_ms);
    critic_ms.push_back(r.timings.critic_ms);
    prior.push_back(r.timings.prior_ms);
    calls += r.calls();
    accepted += r.ok();
    if (progress) progress(k + 1, conditions);
  }
  auto stats = [](const std::vector<double>& v) {
    return nlohmann::ordered_json{
        {"median", percentile(v, 0.5)}, {"p90", percentile(v, 0.9)}, {"max", percentile(v, 1.0)}};
  };
  return {{"conditions", conditions},
          {"seed", seed},
          {"threads", 1},
          {"tau_eac", planner.tau()},
          {"accepted", static_cast<double>(accepted) / conditions},
          {"mean_calls", static_cast<double>(calls) / conditions},
          {"total_ms", stats(total)},
          {"solve_ms", stats(solve)},
          {"critic_ms", stats(critic_ms)},
          {"prior_ms", stats(prior)}};
}

nlohmann::ordered_json benchReplanJson(const deploy::Session& session, int flights,
                                       std::uint64_t seed, double speed_m_s, bool change,
                                       const std::function<void(int, int)>& progress) {
  const planner::Pipeline& pipeline = session.pipeline();
  std::vector<double> replan_ms, first_ms, iterations;
  int late = 0, failed = 0, fallback = 0, completed = 0;
  for (int k = 0; k < flights; ++k) {
    const scene::Condition c =
        deploy::movingCondition(pipeline, seed, static_cast<std::uint64_t>(k), speed_m_s);
    const deploy::MovingFlight f =
        deploy::flyMoving(session, c, seed + static_cast<std::uint64_t>(k), change, true);
    completed += f.outcome.complete();
    for (const deploy::ReplanRecord& r : f.records) {
      if (r.first) {
        first_ms.push_back(r.solve_ms);
        continue;
      }
      replan_ms.push_back(r.solve_ms);
      iterations.push_back(r.iterations);
      late += r.result == "late";
      failed += r.result == "failed";
      fallback += r.fallback;
    }
    if (progress) progress(k + 1, flights);
  }
  const auto spread = [](const std::vector<double>& v) {
    if (v.empty()) return nlohmann::ordered_json(nullptr);
    return nlohmann::ordered_json{{"median", percentile(v, 0.5)},
                                  {"p90", percentile(v, 0.9)},
                                  {"p99", percentile(v, 0.99)},
                                  {"max", *std::max_element(v.begin(), v.end())}};
  };
  const deploy::DeploySettings& d = session.deployed().settings();
  return {{"flights", flights},
          {"seed", seed},
          {"speed_m_s", speed_m_s},
          {"change", change},
          {"threads", 1},
          {"rate_hz", d.replan_rate_hz},
          {"deadline_ms", 1e3 * d.replan_deadline_s},
          {"max_iterations", d.replan_max_iterations},
          {"replans", replan_ms.size()},
          {"replan_ms", spread(replan_ms)},
          {"first_plan_ms", spread(first_ms)},
          {"iterations", spread(iterations)},
          {"late", late},
          {"failed", failed},
          {"fallback", fallback},
          {"completed", completed}};
}

}  // namespace talon::experiments
