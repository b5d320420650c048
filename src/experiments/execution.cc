#include "talon/experiments/execution.h"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <map>

#include "talon/core/error.h"
#include "talon/core/parallel.h"

namespace talon::experiments {

std::vector<ExecutionRun> runExecution(const deploy::Session& session,
                                       const planner::Initializer& init, int conditions,
                                       std::uint64_t seed, int threads,
                                       const std::function<void(int, int)>& progress) {
  const planner::Pipeline& pipeline = session.pipeline();
  std::vector<ExecutionRun> runs(conditions);
  ProgressTicker ticker(conditions, progress);
  parallelFor(
      conditions, threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& workspace, int k) {
        ExecutionRun& run = runs[k];
        run.index = k;
        const planner::PlanResult plan =
            pipeline.plan(pipeline.sampleCondition(seed, k), init, workspace, nullptr, {false});
        run.planned = plan.planned();
        if (plan.planned()) {
          run.passed = plan.passed();
          run.objective = plan.optimization.objective;
          run.outcome = session.fly(plan, k);
        }
        ticker.tick();
      });
  return runs;
}

namespace {
struct Counts {
  int n = 0, planned = 0, passed = 0, complete = 0, passed_failed = 0;
  std::array<int, scene::kTaskEvents - 1> events{};  // the task's first events
  std::map<std::string, int> reasons;
};

Counts count(const std::vector<ExecutionRun>& runs) {
  Counts c;
  c.n = static_cast<int>(runs.size());
  for (const ExecutionRun& r : runs) {
    c.planned += r.planned;
    c.passed += r.passed;
    for (int e = 0; e + 1 < scene::kTaskEvents; ++e)
      c.events[e] += r.outcome.events[e];
    c.complete += r.outcome.complete();
    if (r.planned) ++c.reasons[sim::failureName(r.outcome.failure)];
    c.passed_failed += (r.passed && !r.outcome.complete());
  }
  return c;
}
}  // namespace

nlohmann::ordered_json executionJson(const std::vector<ExecutionRun>& runs, std::uint64_t seed,
                                     scene::TaskKind task) {
  const Counts c = count(runs);
  const auto names = scene::taskEventNames(task);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ExecutionRun& r : runs) {
    nlohmann::ordered_json run{{"index", r.index},
                               {"planned", r.planned},
                               {"passed", r.passed},
                               {"objective", r.objective}};
    for (int e = 0; e + 1 < scene::kTaskEvents; ++e)
      run[names[e]] = r.outcome.events[e];
    run["complete"] = r.outcome.complete();
    run["failure"] = sim::failureName(r.outcome.failure);
    run["detail"] = r.outcome.detail;
    run["object_mass_kg"] = r.outcome.scene.object_mass_kg;
    run["friction"] = r.outcome.scene.friction;
    run["ee_offset_at_touch_m"] = r.outcome.ee_offset_at_touch_m;
    run["tracking_rms_m"] = r.outcome.tracking_rms_m;
    list.push_back(run);
  }
  const double n = std::max(1, c.n);
  nlohmann::ordered_json out{{"conditions", c.n},
                             {"seed", seed},
                             {"task", enumName(task)},
                             {"planned", c.planned},
                             {"passed", c.passed}};
  for (int e = 0; e + 1 < scene::kTaskEvents; ++e)
    out[std::string(names[e]) + "_rate"] = c.events[e] / n;
  out["complete_rate"] = c.complete / n;
  out["failure_reasons"] = c.reasons;
  out["passed_but_failed"] = c.passed_failed;
  out["passed_but_failed_fraction"] =
      c.passed > 0 ? static_cast<double>(c.passed_failed) / c.passed : 0.0;
  out["runs"] = list;
  return out;
}

std::string executionMarkdown(const std::vector<ExecutionRun>& runs, std::uint64_t seed,
                              scene::TaskKind task) {
  const Counts c = count(runs);
  const auto names = scene::taskEventNames(task);
  const double n = std::max(1, c.n);
  std::string md = fmt::format(
      "Plan -> simulator on {} conditions (seed {}):\n\n"
      "| quantity | value |\n|---|---|\n| planned | {} |\n| pass (J <= tau_J) | {} ({:.1f} %) |\n",
      c.n, seed, c.planned, c.passed, 100.0 * c.passed / n);
  for (int e = 0; e + 1 < scene::kTaskEvents; ++e)
    md += fmt::format("| {} | {:.1f} % |\n", names[e], 100.0 * c.events[e] / n);
  md += fmt::format(
      "| complete success | {:.1f} % |\n| passing tau_J but failing in execution | {} of {} "
      "({:.2f} %) |\n",
      100.0 * c.complete / n, c.passed_failed, c.passed,
      c.passed > 0 ? 100.0 * c.passed_failed / c.passed : 0.0);
  for (const auto& [reason, k] : c.reasons)
    md += fmt::format("| outcome `{}` | {} |\n", reason, k);
  return md;
}

RolloutThroughput measureRolloutThroughput(const deploy::Session& session, int rollouts,
                                           std::uint64_t seed, int threads,
                                           const deploy::FlyOptions& options) {
  const planner::Pipeline& pipeline = session.pipeline();
  const std::unique_ptr<planner::Initializer> heuristic = pipeline.heuristic();
  std::vector<planner::PlanResult> plans;
  opt::Workspace workspace = pipeline.makeWorkspace();
  for (int k = 0; k < rollouts; ++k) {
    planner::PlanResult plan =
        pipeline.plan(pipeline.sampleCondition(seed, k), *heuristic, workspace, nullptr, {false});
    if (plan.planned()) plans.push_back(std::move(plan));
  }
  session.simulator();  // the model is compiled before the clock starts
  RolloutThroughput t;
  t.rollouts = static_cast<int>(plans.size());
  t.threads = threads;
  t.outcomes.resize(plans.size());
  const auto start = std::chrono::steady_clock::now();
  parallelFor(
      t.rollouts, threads, [] { return 0; },
      [&](int, int i) { t.outcomes[i] = session.fly(plans[i], i, options); });
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const sim::Outcome& o : t.outcomes) {
    t.simulated_s += o.simulated_s;
    t.stopped_early += o.stopped_early;
  }
  const double steps = t.simulated_s / session.simSettings().timestep_s;
  t.us_per_step_per_thread = steps > 0 ? 1e6 * t.wall_s * threads / steps : 0.0;
  return t;
}

nlohmann::ordered_json rolloutThroughputJson(const deploy::Session& session, int rollouts,
                                             std::uint64_t seed, int threads) {
  const RolloutThroughput t = measureRolloutThroughput(session, rollouts, seed, threads);
  const RolloutThroughput d =
      measureRolloutThroughput(session, rollouts, seed, threads, deploy::kDecided);
  int agree = 0;
  for (std::size_t i = 0; i < t.outcomes.size(); ++i)
    agree += t.outcomes[i].events == d.outcomes[i].events;
  if (agree != t.rollouts)
    throw InternalError(fmt::format("{} of {} rollouts changed their labels when stopped early",
                                    t.rollouts - agree, t.rollouts));
  return {{"rollouts", t.rollouts},
          {"threads", t.threads},
          {"timestep_s", session.simSettings().timestep_s},
          {"wall_s", t.wall_s},
          {"simulated_s", t.simulated_s},
          {"mean_rollout_simulated_s", t.simulated_s / t.rollouts},
          {"rollouts_per_s", t.rollouts / t.wall_s},
          {"four_second_rollouts_per_s", t.simulated_s / 4.0 / t.wall_s},
          {"real_time_factor", t.simulated_s / t.wall_s},
          {"us_per_step_per_thread", t.us_per_step_per_thread},
          {"label_collection",
           {{"wall_s", d.wall_s},
            {"simulated_s", d.simulated_s},
            {"stopped_early", d.stopped_early},
            {"rollouts_per_s", d.rollouts / d.wall_s},
            {"four_second_rollouts_per_s_equivalent", t.simulated_s / 4.0 / d.wall_s},
            {"speedup", t.wall_s / d.wall_s},
            {"labels_agree", agree}}}};
}

}  // namespace talon::experiments
