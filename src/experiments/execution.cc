#include "talon/experiments/execution.h"

#include <fmt/format.h>

#include <chrono>
#include <map>

#include "talon/core/parallel.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

std::vector<ExecutionRun> runExecution(const planner::Pipeline& pipeline,
                                       const planner::Initializer& init,
                                       const sim::Simulator& simulator, int conditions,
                                       std::uint64_t seed, int threads,
                                       const std::function<void(int, int)>& progress) {
  std::vector<ExecutionRun> runs(conditions);
  ProgressTicker ticker(conditions, progress);
  const double rate_hz = simulator.settings().reference_rate_hz;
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
          run.outcome = simulator.run(
              pipeline.model().sampleTrajectory(plan.condition, plan.optimization.z, rate_hz), k);
        }
        ticker.tick();
      });
  return runs;
}

sim::Outcome flyDecided(const sim::Simulator& simulator, const planner::Pipeline& pipeline,
                        const scene::Condition& condition, const VecX& z, std::uint64_t seed) {
  try {
    return simulator.run(
        pipeline.model().sampleTrajectory(condition, z, simulator.settings().reference_rate_hz),
        seed, sim::RunOptions{true});
  } catch (const InputError&) {
    sim::Outcome o;
    o.failure = sim::Failure::kDiverged;  // a reference it cannot fly
    return o;
  }
}

namespace {
struct Counts {
  int n = 0, planned = 0, passed = 0, contact = 0, lift = 0, complete = 0, passed_failed = 0;
  std::map<std::string, int> reasons;
};

Counts count(const std::vector<ExecutionRun>& runs) {
  Counts c;
  c.n = static_cast<int>(runs.size());
  for (const ExecutionRun& r : runs) {
    c.planned += r.planned;
    c.passed += r.passed;
    c.contact += r.outcome.contact;
    c.lift += r.outcome.lift;
    c.complete += r.outcome.complete;
    if (r.planned) ++c.reasons[sim::failureName(r.outcome.failure)];
    c.passed_failed += (r.passed && !r.outcome.complete);
  }
  return c;
}
}  // namespace

nlohmann::ordered_json executionJson(const std::vector<ExecutionRun>& runs, std::uint64_t seed) {
  const Counts c = count(runs);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ExecutionRun& r : runs)
    list.push_back({{"index", r.index},
                    {"planned", r.planned},
                    {"passed", r.passed},
                    {"objective", r.objective},
                    {"contact", r.outcome.contact},
                    {"lift", r.outcome.lift},
                    {"complete", r.outcome.complete},
                    {"failure", sim::failureName(r.outcome.failure)},
                    {"detail", r.outcome.detail},
                    {"object_mass_kg", r.outcome.scene.object_mass_kg},
                    {"friction", r.outcome.scene.friction},
                    {"ee_offset_at_touch_m", r.outcome.ee_offset_at_touch_m},
                    {"tracking_rms_m", r.outcome.tracking_rms_m}});
  const double n = std::max(1, c.n);
  return {{"conditions", c.n},
          {"seed", seed},
          {"planned", c.planned},
          {"passed", c.passed},
          {"contact_rate", c.contact / n},
          {"lift_rate", c.lift / n},
          {"complete_rate", c.complete / n},
          {"failure_reasons", c.reasons},
          {"passed_but_failed", c.passed_failed},
          {"passed_but_failed_fraction",
           c.passed > 0 ? static_cast<double>(c.passed_failed) / c.passed : 0.0},
          {"runs", list}};
}

std::string executionMarkdown(const std::vector<ExecutionRun>& runs, std::uint64_t seed) {
  const Counts c = count(runs);
  const double n = std::max(1, c.n);
  std::string md = fmt::format(
      "Plan -> simulator on {} conditions (seed {}):\n\n"
      "| quantity | value |\n|---|---|\n| planned | {} |\n| pass (J <= tau_J) | {} ({:.1f} %) |\n"
      "| contact | {:.1f} % |\n| lift | {:.1f} % |\n| complete success | {:.1f} % |\n"
      "| passing tau_J but failing in execution | {} of {} ({:.2f} %) |\n",
      c.n, seed, c.planned, c.passed, 100.0 * c.passed / n, 100.0 * c.contact / n,
      100.0 * c.lift / n, 100.0 * c.complete / n, c.passed_failed, c.passed,
      c.passed > 0 ? 100.0 * c.passed_failed / c.passed : 0.0);
  for (const auto& [reason, k] : c.reasons)
    md += fmt::format("| outcome `{}` | {} |\n", reason, k);
  return md;
}

RolloutThroughput measureRolloutThroughput(const planner::Pipeline& pipeline,
                                           const sim::Simulator& simulator, int rollouts,
                                           std::uint64_t seed, int threads,
                                           const sim::RunOptions& options) {
  const std::unique_ptr<planner::Initializer> heuristic = pipeline.heuristic();
  const double rate_hz = simulator.settings().reference_rate_hz;
  std::vector<sim::Reference> refs;
  opt::Workspace workspace = pipeline.makeWorkspace();
  for (int k = 0; k < rollouts; ++k) {
    const planner::PlanResult plan =
        pipeline.plan(pipeline.sampleCondition(seed, k), *heuristic, workspace, nullptr, {false});
    if (plan.planned())
      refs.push_back(
          pipeline.model().sampleTrajectory(plan.condition, plan.optimization.z, rate_hz));
  }
  RolloutThroughput t;
  t.rollouts = static_cast<int>(refs.size());
  t.threads = threads;
  t.outcomes.resize(refs.size());
  const auto start = std::chrono::steady_clock::now();
  parallelFor(
      t.rollouts, threads, [] { return 0; },
      [&](int, int i) { t.outcomes[i] = simulator.run(refs[i], i, options); });
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const sim::Outcome& o : t.outcomes) {
    t.simulated_s += o.simulated_s;
    t.stopped_early += o.stopped_early;
  }
  const double steps = t.simulated_s / simulator.settings().timestep_s;
  t.us_per_step_per_thread = steps > 0 ? 1e6 * t.wall_s * threads / steps : 0.0;
  return t;
}

}  // namespace talon::experiments
