#include "talon/experiments/budget.h"

#include <fmt/format.h>

#include "talon/core/error.h"
#include "talon/core/statistics.h"
#include "talon/experiments/init_comparison.h"
#include "talon/planner/batch.h"

namespace talon::experiments {

std::vector<int> defaultBudgetCaps() {
  return {5, 10, 20, 40, 60, 80, 120, 400};
}

nlohmann::ordered_json runBudget(const deploy::Session& session, const std::vector<int>& caps,
                                 const std::vector<std::string>& methods,
                                 const std::string& offline_prior, std::uint64_t seed, int n,
                                 int threads, const std::function<void(int, int)>& progress) {
  if (caps.empty()) throw InputError("--caps: name at least one iteration cap");
  for (const int cap : caps)
    if (cap < 1 || cap > 100000)
      throw InputError(fmt::format("--caps: {} is not an iteration cap in [1, 100000]", cap));
  if (n < 1) throw InputError("--conditions must be >= 1");
  const planner::Pipeline& base = session.pipeline();
  const int total = static_cast<int>(caps.size() * methods.size()) * n;
  int done = 0;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const int cap : caps) {
    const planner::Pipeline p = base.withIterationLimit(cap);
    const auto owned = namedInitializers(p, methods, offline_prior, session.files().prior);
    for (const auto& [name, init] : owned) {
      const std::vector<planner::PlanResult> plans =
          planner::planConditions(p, *init, seed, n, threads, {}, [&](int d, int) {
            if (progress) progress(done + d, total);
          });
      done += n;
      const planner::PlanSummary sum = planner::summarize(plans);
      const Interval w = wilson(sum.passed, sum.conditions);
      rows.push_back({{"cap", cap},
                      {"method", name},
                      {"conditions", sum.conditions},
                      {"passed", sum.passed},
                      {"pass_wilson95", {w.lo, w.hi}},
                      {"usable", sum.usable},
                      {"passed_not_usable", sum.passed_not_usable},
                      {"median_objective", sum.objective.p50},
                      {"median_iterations", sum.iterations.p50},
                      {"median_solve_ms", sum.solve_ms.p50}});
    }
  }
  return {{"seed", seed},
          {"conditions", n},
          {"tau_J", base.optimizer().calibration.tau_J},
          {"pass_test", enumName(base.optimizer().calibration.test)},
          {"methods", methods},
          {"caps", caps},
          {"rows", rows}};
}

std::string budgetMarkdown(const nlohmann::ordered_json& j) {
  const std::vector<std::string> methods = j.at("methods").get<std::vector<std::string>>();
  std::string md = fmt::format(
      "Planning budget ({} conditions of seed {}; a plan passes when its {} <= tau_J {}): pass "
      "rate [95 % interval], usable rate and median J per iteration cap tau_iter.\n\n| cap |",
      j.at("conditions").get<int>(), j.at("seed").get<std::uint64_t>(),
      j.at("pass_test").get<std::string>(), j.at("tau_J").get<double>());
  for (const std::string& m : methods)
    md += fmt::format(" {} pass | {} usable | {} median J |", m, m, m);
  md += "\n|---|";
  for (std::size_t i = 0; i < methods.size(); ++i)
    md += "---|---|---|";
  md += "\n";
  const auto& rows = j.at("rows");
  for (std::size_t r = 0; r < rows.size(); r += methods.size()) {
    md += fmt::format("| {} |", rows[r].at("cap").get<int>());
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const auto& row = rows[r + i];
      const int n = row.at("conditions").get<int>();
      const auto w = row.at("pass_wilson95");
      md += fmt::format(" {:.1f} % [{:.1f}, {:.1f}] | {:.1f} % | {:.1f} |",
                        100.0 * row.at("passed").get<int>() / n, 100.0 * w[0].get<double>(),
                        100.0 * w[1].get<double>(), 100.0 * row.at("usable").get<int>() / n,
                        row.at("median_objective").get<double>());
    }
    md += "\n";
  }
  return md;
}

}  // namespace talon::experiments
