#include "talon/experiments/init_comparison.h"

#include <fmt/format.h>

#include "talon/core/error.h"

namespace talon::experiments {

using planner::PlanSummary;

std::vector<std::pair<std::string, std::unique_ptr<planner::Initializer>>> namedInitializers(
    const planner::Pipeline& pipeline, const std::vector<std::string>& names,
    const std::string& offline_path, const std::string& online_path) {
  std::vector<std::pair<std::string, std::unique_ptr<planner::Initializer>>> out;
  for (const std::string& m : names) {
    if (m == "heuristic")
      out.emplace_back(m, pipeline.heuristic());
    else if (m == "offline" || m == "online")
      out.emplace_back(m, pipeline.prior(m == "offline" ? offline_path : online_path, m));
    else
      throw InputError("--methods: unknown method '" + m + "' (heuristic, offline, online)");
  }
  if (out.empty()) throw InputError("--methods: name at least one initializer");
  return out;
}

InitComparison compareInitializers(
    const planner::Pipeline& pipeline,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& initializers,
    std::uint64_t seed, int n, int threads,
    const std::function<void(const std::string&, int, int)>& progress) {
  InitComparison c;
  for (const auto& [name, init] : initializers) {
    c.methods.push_back(name);
    c.summaries.push_back(planner::summarize(planner::planConditions(
        pipeline, *init, seed, n, threads, {}, [&, name = name](int d, int total) {
          if (progress) progress(name, d, total);
        })));
  }
  return c;
}

nlohmann::ordered_json comparisonJson(const InitComparison& c, std::uint64_t seed, double tau_J) {
  nlohmann::ordered_json out{{"conditions", c.summaries.empty() ? 0 : c.summaries[0].conditions},
                             {"seed", seed},
                             {"tau_J", tau_J}};
  for (std::size_t i = 0; i < c.methods.size(); ++i) {
    nlohmann::ordered_json m = planner::summaryJson(c.summaries[i]);
    m["iterations"] = c.summaries[i].iteration_counts;
    m["objectives"] = c.summaries[i].objectives;
    out["methods"][c.methods[i]] = m;
  }
  return out;
}

std::string comparisonMarkdown(const InitComparison& c) {
  std::string md =
      "| method | pass (J <= tau_J) | usable | init failures | median J | median iterations | "
      "median solve [ms] | p90 solve [ms] | grasp position error p50 / p90 [mm] |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < c.methods.size(); ++i) {
    const PlanSummary& s = c.summaries[i];
    md += fmt::format(
        "| {} | {:.2f} % | {:.2f} % | {} | {:.1f} | {:.0f} | {:.2f} | {:.2f} | {:.2f} / {:.2f} |\n",
        c.methods[i], 100 * s.passRate(), 100 * s.usableRate(), s.init_failures, s.objective.p50,
        s.iterations.p50, s.solve_ms.p50, s.solve_ms.p90, 1e3 * s.position_m.p50,
        1e3 * s.position_m.p90);
  }
  return md;
}

}  // namespace talon::experiments
