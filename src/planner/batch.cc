#include "talon/planner/batch.h"

#include <fmt/format.h>

#include "talon/core/parallel.h"
#include "talon/core/statistics.h"

namespace talon::planner {

std::vector<PlanResult> planConditions(const Pipeline& pipeline, const Initializer& init,
                                       std::uint64_t seed, int n, int threads,
                                       const PlanOptions& options,
                                       const std::function<void(int, int)>& progress) {
  std::vector<PlanResult> plans(n);
  ProgressTicker ticker(n, progress);
  parallelFor(
      n, threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& workspace, int k) {
        plans[k] =
            pipeline.plan(pipeline.sampleCondition(seed, k), init, workspace, nullptr, options);
        ticker.tick();
      });
  return plans;
}

namespace {
Quantiles quantiles(const std::vector<double>& v) {
  return {percentile(v, 0.5), percentile(v, 0.9), percentile(v, 0.99)};
}

nlohmann::ordered_json quantilesJson(const Quantiles& q) {
  return {{"p50", q.p50}, {"p90", q.p90}, {"p99", q.p99}};
}
}  // namespace

double PlanSummary::agreement() const {
  const int planned = conditions - init_failures;
  return planned > 0 ? static_cast<double>(agree) / planned : 0.0;
}

PlanSummary summarize(const std::vector<PlanResult>& plans) {
  PlanSummary s;
  s.conditions = static_cast<int>(plans.size());
  std::vector<double> solve, init, inspect, pos, vel, dir;
  for (const PlanResult& p : plans) {
    init.push_back(p.timings.init_ms);
    if (!p.planned()) {
      ++s.init_failures;
      continue;
    }
    const opt::OptimizationResult& r = p.optimization;
    s.passed += p.passed();
    s.usable += p.usable();
    s.agree += (p.passed() == p.usable());
    s.passed_not_usable += (p.passed() && !p.usable());
    s.objectives.push_back(r.objective);
    s.iteration_counts.push_back(r.iterations);
    solve.push_back(p.timings.solve_ms);
    inspect.push_back(p.timings.inspect_ms);
    pos.push_back(r.grasp.position_m);
    vel.push_back(r.grasp.velocity_m_s);
    dir.push_back(r.grasp.thrust_direction_deg);
  }
  s.objective = quantiles(s.objectives);
  s.iterations = quantiles(s.iteration_counts);
  s.solve_ms = quantiles(solve);
  s.init_ms = quantiles(init);
  s.inspect_ms = quantiles(inspect);
  s.position_m = quantiles(pos);
  s.velocity_m_s = quantiles(vel);
  s.thrust_direction_deg = quantiles(dir);
  return s;
}

nlohmann::ordered_json summaryJson(const PlanSummary& s) {
  return {{"conditions", s.conditions},
          {"init_failures", s.init_failures},
          {"pass_rate", s.passRate()},
          {"usable_rate", s.usableRate()},
          {"pass_usable_agreement", s.agreement()},
          {"passed_but_not_usable", s.passed_not_usable},
          {"median_objective", s.objective.p50},
          {"median_iterations", s.iterations.p50},
          {"solve_ms", {{"median", s.solve_ms.p50}, {"p90", s.solve_ms.p90}}},
          {"init_ms", {{"median", s.init_ms.p50}, {"p90", s.init_ms.p90}}},
          {"inspect_ms", {{"median", s.inspect_ms.p50}, {"p90", s.inspect_ms.p90}}},
          {"grasp_errors",
           {{"position_m", quantilesJson(s.position_m)},
            {"velocity_m_s", quantilesJson(s.velocity_m_s)},
            {"thrust_direction_deg", quantilesJson(s.thrust_direction_deg)}}}};
}

nlohmann::ordered_json runsJson(const std::vector<PlanResult>& plans) {
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const PlanResult& p = plans[k];
    if (!p.planned()) {
      runs.push_back({{"index", k}, {"status", "init_failed"}, {"failure", p.init.message}});
      continue;
    }
    runs.push_back({{"index", k},
                    {"objective", p.optimization.objective},
                    {"iterations", p.optimization.iterations},
                    {"solve_ms", p.timings.solve_ms},
                    {"init_ms", p.timings.init_ms},
                    {"passed", p.passed()},
                    {"usable", p.usable()},
                    {"status", opt::statusName(p.optimization.status)},
                    {"failure", p.report.failure}});
  }
  return runs;
}

}  // namespace talon::planner
