#include "talon/experiments/init_comparison.h"

#include <fmt/format.h>

#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <utility>

#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/planner/trajectory_file.h"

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

std::vector<std::pair<std::string, const planner::Initializer*>> initializerViews(
    const std::vector<std::pair<std::string, std::unique_ptr<planner::Initializer>>>& owned) {
  std::vector<std::pair<std::string, const planner::Initializer*>> out;
  for (const auto& [name, init] : owned)
    out.emplace_back(name, init.get());
  return out;
}

InitComparison compareInitializers(
    const deploy::Session& session,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& initializers,
    std::uint64_t seed, int n, int threads,
    const std::function<void(const std::string&, int, int)>& progress, bool fly) {
  const planner::Pipeline& pipeline = session.pipeline();
  if (fly) session.simulator();  // a scene it cannot fly is refused before any planning
  InitComparison c;
  c.task = pipeline.scene().task;
  for (const auto& [name, init] : initializers) {
    c.methods.push_back(name);
    const std::vector<planner::PlanResult> plans = planner::planConditions(
        pipeline, *init, seed, n, threads, {}, [&, name = name](int d, int total) {
          if (progress) progress(name, fly ? d / 4 : d, total);
        });
    c.summaries.push_back(planner::summarize(plans));
    if (!fly) continue;
    std::vector<sim::Outcome> outcomes(n);
    std::atomic<int> done{0};
    std::mutex mutex;
    parallelFor(
        n, threads, [] { return 0; },
        [&](int, int k) {
          // The paper's rule: a scene succeeds only if its plan passed and then completed; a plan
          // that fails the pass test is an analytical failure, not flown.
          if (plans[k].planned() && plans[k].passed()) {
            outcomes[k] = session.fly(plans[k], k);
          } else {
            outcomes[k].task = c.task;
            outcomes[k].failure = sim::Failure::kNotFlown;
            outcomes[k].detail = plans[k].planned() ? "did not pass" : "no initialization";
          }
          const int d = ++done;
          std::lock_guard<std::mutex> lock(mutex);
          if (progress) progress(name, n / 4 + d * 3 / 4, n);
        });
    c.outcomes.push_back(std::move(outcomes));
  }
  return c;
}

namespace {
struct ExecutionCounts {
  int n = 0;
  std::array<int, scene::kTaskEvents> events{};  // rollouts with each of the task's events
  int analytical = 0;                            // not passed (or not planned): not flown
  std::map<std::string, int> failures;           // the physical ones, by reason
  std::vector<double> gate_clearance_m;  // the gate: closest approach to a bar, flown rollouts
  int flown() const { return n - analytical; }
  int physical() const { return flown() - events.back(); }  // flown plans that did not complete
};

ExecutionCounts countOutcomes(const std::vector<sim::Outcome>& outcomes) {
  ExecutionCounts e;
  e.n = static_cast<int>(outcomes.size());
  for (const sim::Outcome& o : outcomes) {
    for (int k = 0; k < scene::kTaskEvents; ++k)
      e.events[k] += o.events[k];
    if (o.failure != sim::Failure::kNotFlown && o.task == scene::TaskKind::kGate)
      e.gate_clearance_m.push_back(o.gate_clearance_m);
    if (o.failure == sim::Failure::kNotFlown)
      ++e.analytical;
    else if (!o.complete())
      ++e.failures[sim::failureName(o.failure)];
  }
  return e;
}

struct PairedOutcomes {
  int only_a = 0, only_b = 0;  // scenes that only a (only b) completes
};

PairedOutcomes pairOutcomes(const std::vector<sim::Outcome>& a,
                            const std::vector<sim::Outcome>& b) {
  PairedOutcomes d;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    d.only_a += a[k].complete() && !b[k].complete();
    d.only_b += !a[k].complete() && b[k].complete();
  }
  return d;
}

// Every pair of methods (i < j) with their paired outcomes.
struct MethodPair {
  std::size_t a, b;
  PairedOutcomes d;
};
std::vector<MethodPair> methodPairs(const InitComparison& c) {
  std::vector<MethodPair> pairs;
  for (std::size_t i = 0; i < c.outcomes.size(); ++i)
    for (std::size_t j = i + 1; j < c.outcomes.size(); ++j)
      pairs.push_back({i, j, pairOutcomes(c.outcomes[i], c.outcomes[j])});
  return pairs;
}

nlohmann::ordered_json meanJson(const std::vector<double>& values) {
  const MeanInterval m = meanInterval(values);
  return {{"mean", m.mean}, {"ci95", {m.ci95.lo, m.ci95.hi}}, {"n", m.n}};
}

std::string meanText(const std::vector<double>& values, double scale, int digits) {
  const MeanInterval m = meanInterval(values);
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", scale * m.mean, digits, scale * m.ci95.lo,
                     digits, scale * m.ci95.hi, digits);
}

// b minus a, per condition, of the objective and the iterations; none unless both planned every
// condition.
std::optional<std::pair<std::vector<double>, std::vector<double>>> pairedDifferences(
    const PlanSummary& a, const PlanSummary& b) {
  if (a.init_failures != 0 || b.init_failures != 0 || a.conditions != b.conditions ||
      a.objectives.size() != b.objectives.size() || a.objectives.empty())
    return std::nullopt;
  std::pair<std::vector<double>, std::vector<double>> d;
  for (std::size_t k = 0; k < a.objectives.size(); ++k) {
    d.first.push_back(b.objectives[k] - a.objectives[k]);
    d.second.push_back(b.iteration_counts[k] - a.iteration_counts[k]);
  }
  return d;
}

nlohmann::ordered_json rateJson(int k, int n) {
  const Interval w = wilson(k, n);
  return {{"rate", n > 0 ? static_cast<double>(k) / n : 0.0}, {"wilson95", {w.lo, w.hi}}};
}

std::string rateText(int k, int n) {
  const Interval w = wilson(k, n);
  return fmt::format("{:.2f} % [{:.2f}, {:.2f}]", 100.0 * k / std::max(1, n), 100 * w.lo,
                     100 * w.hi);
}

// The paper's numbers (Q1, 5,000 scenes): pass and complete success.
const std::map<std::string, std::pair<double, double>> kPaperQ1 = {
    {"heuristic", {84.50, 83.04}}, {"offline", {93.16, 89.84}}, {"online", {97.76, 96.26}}};
}  // namespace

nlohmann::ordered_json comparisonJson(const InitComparison& c, std::uint64_t seed, double tau_J) {
  nlohmann::ordered_json out{{"conditions", c.summaries.empty() ? 0 : c.summaries[0].conditions},
                             {"seed", seed},
                             {"task", enumName(c.task)},
                             {"tau_J", tau_J}};
  for (std::size_t i = 0; i < c.methods.size(); ++i) {
    nlohmann::ordered_json m = planner::summaryJson(c.summaries[i]);
    // The cross-task table's columns: mean cost and iterations over the planned runs.
    m["mean_objective"] = meanJson(c.summaries[i].objectives);
    m["mean_iterations"] = meanJson(c.summaries[i].iteration_counts);
    m["iterations"] = c.summaries[i].iteration_counts;
    m["objectives"] = c.summaries[i].objectives;
    if (i < c.outcomes.size()) {
      const ExecutionCounts e = countOutcomes(c.outcomes[i]);
      const auto names = scene::taskEventNames(c.task);
      for (int k = 0; k < scene::kTaskEvents; ++k)
        m["execution"][names[k]] = rateJson(e.events[k], e.n);
      if (!e.gate_clearance_m.empty())
        m["execution"]["gate_clearance_m"] = {{"min", percentile(e.gate_clearance_m, 0.0)},
                                              {"p5", percentile(e.gate_clearance_m, 0.05)},
                                              {"p50", percentile(e.gate_clearance_m, 0.5)},
                                              {"sensing_limit", sim::kGateSensingM}};
      m["execution"]["analytical_failures"] = e.analytical;
      m["execution"]["failures"] = e.failures;
      m["pass"] = rateJson(c.summaries[i].passed, c.summaries[i].conditions);
      // Of the plans that passed (and were flown), how many failed physically.
      m["execution"]["physical_failures_of_passed"] = rateJson(e.physical(), e.flown());
    }
    out["methods"][c.methods[i]] = m;
  }
  // The paired differences of cost and iterations (b minus a on the same conditions), when
  // every condition was planned by both (the per-run lists then align by condition).
  for (std::size_t i = 0; i < c.methods.size(); ++i)
    for (std::size_t j = i + 1; j < c.methods.size(); ++j)
      if (const auto d = pairedDifferences(c.summaries[i], c.summaries[j]))
        out["paired_differences"].push_back({{"a", c.methods[i]},
                                             {"b", c.methods[j]},
                                             {"objective", meanJson(d->first)},
                                             {"iterations", meanJson(d->second)}});
  // Does the outcome depend on the plan? Scenes whose complete label differs between methods.
  for (const MethodPair& p : methodPairs(c))
    out["paired"].push_back({{"a", c.methods[p.a]},
                             {"b", c.methods[p.b]},
                             {"differ", p.d.only_a + p.d.only_b},
                             {"only_a_complete", p.d.only_a},
                             {"only_b_complete", p.d.only_b}});
  return out;
}

std::string comparisonMarkdown(const InitComparison& c) {
  std::string md =
      "| method | pass (J <= tau_J) | usable | init failures | median J | median iterations | "
      "median solve [ms] | p90 solve [ms] | position error at t_g p50 / p90 [mm] |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < c.methods.size(); ++i) {
    const PlanSummary& s = c.summaries[i];
    md += fmt::format(
        "| {} | {:.2f} % | {:.2f} % | {} | {:.1f} | {:.0f} | {:.2f} | {:.2f} | {:.2f} / {:.2f} |\n",
        c.methods[i], 100 * s.passRate(), 100 * s.usableRate(), s.init_failures, s.objective.p50,
        s.iterations.p50, s.solve_ms.p50, s.solve_ms.p90, 1e3 * s.position_m.p50,
        1e3 * s.position_m.p90);
  }
  md +=
      "\nMean cost and iterations over the planned runs (the cross-task table's columns; 95 % "
      "intervals):\n\n| method | mean J | mean iterations |\n|---|---|---|\n";
  for (std::size_t i = 0; i < c.methods.size(); ++i)
    md +=
        fmt::format("| {} | {} | {} |\n", c.methods[i], meanText(c.summaries[i].objectives, 1.0, 1),
                    meanText(c.summaries[i].iteration_counts, 1.0, 1));
  std::string paired;
  for (std::size_t i = 0; i < c.methods.size(); ++i)
    for (std::size_t j = i + 1; j < c.methods.size(); ++j)
      if (const auto d = pairedDifferences(c.summaries[i], c.summaries[j]))
        paired += fmt::format("| {} - {} | {} | {} |\n", c.methods[j], c.methods[i],
                              meanText(d->first, 1.0, 2), meanText(d->second, 1.0, 2));
  if (!paired.empty())
    md +=
        "\nPaired differences on the same conditions (95 % intervals):\n\n| methods | J | "
        "iterations |\n|---|---|---|\n" +
        paired;
  if (c.outcomes.empty()) return md;
  const auto names = scene::taskEventNames(c.task);
  const bool grasp = c.task == scene::TaskKind::kGrasp;
  md += fmt::format(
      "\nClosed loop ({}95 % Wilson intervals):\n\n"
      "| method | pass | {} | {} | {} | paper pass / complete | analytical failures "
      "(not flown) | physical failures |\n"
      "|---|---|---|---|---|---|---|---|\n",
      grasp ? "the Q1 table's first columns; paper: 5,000 scenes; " : "", names[0], names[1],
      names[2]);
  std::string physical = "\nPassed plans that fail physically:";
  std::string clearance;  // the gate's flown clearance
  for (std::size_t i = 0; i < c.methods.size() && i < c.outcomes.size(); ++i) {
    const ExecutionCounts e = countOutcomes(c.outcomes[i]);
    physical += fmt::format("{} {} {} of {} ({})", i == 0 ? "" : ";", c.methods[i], e.physical(),
                            e.flown(), rateText(e.physical(), e.flown()));
    if (!e.gate_clearance_m.empty())
      clearance += fmt::format("{} {} {:.1f} / {:.1f} / {:.1f}", clearance.empty() ? "" : ";",
                               c.methods[i], 1e3 * percentile(e.gate_clearance_m, 0.0),
                               1e3 * percentile(e.gate_clearance_m, 0.05),
                               1e3 * percentile(e.gate_clearance_m, 0.5));
    std::string failures;
    for (const auto& [reason, k] : e.failures)
      failures += fmt::format("{}{} {}", failures.empty() ? "" : ", ", reason, k);
    const auto paper = grasp ? kPaperQ1.find(c.methods[i]) : kPaperQ1.end();
    md += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {} |\n", c.methods[i],
        rateText(c.summaries[i].passed, c.summaries[i].conditions), rateText(e.events[0], e.n),
        rateText(e.events[1], e.n), rateText(e.events[2], e.n),
        paper == kPaperQ1.end()
            ? std::string("-")
            : fmt::format("{:.2f} / {:.2f} %", paper->second.first, paper->second.second),
        e.analytical, failures.empty() ? "-" : failures);
  }
  if (!clearance.empty())
    md += fmt::format(
        "\nClosest flown approach of the robot to a bar, min / p5 / median [mm] (sensed up to "
        "{:.0f} mm; the planner keeps gate.margin_m):{}.\n",
        1e3 * sim::kGateSensingM, clearance);
  md += physical + ".\nScenes whose outcome (complete or not) differs between two methods:";
  const char* separator = "";
  for (const MethodPair& p : methodPairs(c)) {
    md += fmt::format("{} {} / {} {} ({} only {}, {} only {})", separator, c.methods[p.a],
                      c.methods[p.b], p.d.only_a + p.d.only_b, p.d.only_a, c.methods[p.a],
                      p.d.only_b, c.methods[p.b]);
    separator = ";";
  }
  return md + ".\n";
}

}  // namespace talon::experiments
