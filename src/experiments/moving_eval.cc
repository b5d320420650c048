#include "talon/experiments/moving_eval.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/experiments/rates.h"

namespace talon::experiments {

MovingEval evalMoving(const deploy::Session& session, int conditions, std::uint64_t seed,
                      const std::vector<double>& speeds, int threads,
                      std::function<void(int, int)> progress) {
  MovingEval e;
  e.seed = seed;
  e.conditions = conditions;
  e.speeds = speeds;
  e.deadline_s = session.deployed().settings().replan_deadline_s;
  const int per_speed = 4 * conditions;
  const int n = static_cast<int>(speeds.size()) * per_speed;
  e.runs.resize(n);
  const planner::Pipeline& pipeline = session.pipeline();
  session.deployed();  // loaded before the threads start
  session.simulator();
  ProgressTicker ticker(n, std::move(progress));
  parallelFor(
      n, threads, [] { return 0; },
      [&](int&, int i) {
        MovingRun& r = e.runs[i];
        r.speed_m_s = speeds[i / per_speed];
        const int j = i % per_speed;
        r.change = (j / (2 * conditions)) == 1;
        r.replan = ((j / conditions) % 2) == 1;
        r.condition = j % conditions;
        const scene::Condition c = deploy::movingCondition(
            pipeline, seed, static_cast<std::uint64_t>(r.condition), r.speed_m_s);
        const deploy::MovingFlight f = deploy::flyMoving(
            session, c, seed + static_cast<std::uint64_t>(r.condition), r.change, r.replan);
        r.complete = f.outcome.complete();
        r.failure = sim::failureName(f.outcome.failure);
        r.offset_m = f.outcome.ee_offset_at_touch_m;
        r.plans = static_cast<int>(f.records.size());
        for (const deploy::ReplanRecord& p : f.records) {
          if (p.first) {  // the first plan (retried at each observation until one passes)
            r.first_ms = p.solve_ms;
            r.first_failed += p.result == "failed";
            continue;
          }
          r.replan_ms.push_back(p.solve_ms);
          r.switched += p.result == "switched";
          r.late += p.result == "late";
          r.failed += p.result == "failed";
          r.fallback += p.fallback;
          if (p.result == "switched") {
            r.jump_p = std::max(r.jump_p, p.jump_p);
            r.jump_v = std::max(r.jump_v, p.jump_v);
            r.jump_a = std::max(r.jump_a, p.jump_a);
          }
        }
        ticker.tick();
      });
  return e;
}

namespace {

const char* methodName(bool replan) {
  return replan ? "replanned" : "open_loop";
}

// The runs of one cell (speed, change, method).
std::vector<const MovingRun*> cell(const MovingEval& e, double speed, bool change, bool replan) {
  std::vector<const MovingRun*> out;
  for (const MovingRun& r : e.runs)
    if (r.speed_m_s == speed && r.change == change && r.replan == replan) out.push_back(&r);
  return out;
}

std::string rateText(int k, int n) {
  const Interval ci = wilson(k, n);
  return fmt::format("{:.1f} % [{:.1f}, {:.1f}]", n > 0 ? 100.0 * k / n : 0.0, 100.0 * ci.lo,
                     100.0 * ci.hi);
}

struct Latency {
  std::vector<double> ms;
  int replans = 0, late = 0, failed = 0, fallback = 0;
  double jump_p = 0.0, jump_v = 0.0, jump_a = 0.0;
};

Latency latency(const MovingEval& e) {
  Latency l;
  for (const MovingRun& r : e.runs) {
    if (!r.replan) continue;
    l.ms.insert(l.ms.end(), r.replan_ms.begin(), r.replan_ms.end());
    l.replans += static_cast<int>(r.replan_ms.size());
    l.late += r.late;
    l.failed += r.failed;
    l.fallback += r.fallback;
    l.jump_p = std::max(l.jump_p, r.jump_p);
    l.jump_v = std::max(l.jump_v, r.jump_v);
    l.jump_a = std::max(l.jump_a, r.jump_a);
  }
  return l;
}

// Counts of @p ms in bins of 0.25 ms from 0 to past the largest.
nlohmann::ordered_json histogram(const std::vector<double>& ms) {
  constexpr double kBinMs = 0.25;
  const double top = ms.empty() ? kBinMs : *std::max_element(ms.begin(), ms.end());
  const int bins = std::max(1, static_cast<int>(std::ceil(top / kBinMs + 1e-9)));
  std::vector<int> counts(bins, 0);
  for (double m : ms)
    ++counts[std::clamp(static_cast<int>(m / kBinMs), 0, bins - 1)];
  std::vector<double> edges(bins + 1);
  for (int i = 0; i <= bins; ++i)
    edges[i] = i * kBinMs;
  return {{"edges", edges}, {"counts", counts}};
}

}  // namespace

nlohmann::ordered_json movingEvalJson(const MovingEval& e) {
  nlohmann::ordered_json cells = nlohmann::ordered_json::array();
  for (double speed : e.speeds)
    for (bool change : {false, true})
      for (bool replan : {false, true}) {
        const std::vector<const MovingRun*> runs = cell(e, speed, change, replan);
        int ok = 0;
        std::map<std::string, int> failures;
        std::vector<double> offsets;
        for (const MovingRun* r : runs) {
          ok += r->complete;
          if (!r->complete) ++failures[r->failure];
          if (r->offset_m >= 0.0) offsets.push_back(r->offset_m);
        }
        nlohmann::ordered_json f = nlohmann::ordered_json::object();
        for (const auto& [name, count] : failures)
          f[name] = count;
        cells.push_back({{"speed_m_s", speed},
                         {"change", change},
                         {"method", methodName(replan)},
                         {"success", rateJson(ok, static_cast<int>(runs.size()))},
                         {"offset_at_touch_m_p50",
                          offsets.empty() ? nlohmann::ordered_json(nullptr)
                                          : nlohmann::ordered_json(percentile(offsets, 0.5))},
                         {"failures", f}});
      }
  const Latency l = latency(e);
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const MovingRun& r : e.runs)
    runs.push_back({{"speed_m_s", r.speed_m_s},
                    {"change", r.change},
                    {"method", methodName(r.replan)},
                    {"condition", r.condition},
                    {"complete", r.complete},
                    {"failure", r.failure},
                    {"offset_at_touch_m", r.offset_m},
                    {"plans", r.plans},
                    {"late", r.late},
                    {"failed", r.failed},
                    {"fallback", r.fallback},
                    {"first_failed", r.first_failed},
                    {"first_plan_ms", r.first_ms}});
  return {{"format", "talon-eval-moving"},
          {"seed", e.seed},
          {"conditions", e.conditions},
          {"speeds_m_s", e.speeds},
          {"cells", cells},
          {"replanning",
           {{"replans", l.replans},
            {"deadline_s", e.deadline_s},
            {"histogram_ms", histogram(l.ms)},
            {"latency_ms",
             l.ms.empty()
                 ? nlohmann::ordered_json(nullptr)
                 : nlohmann::ordered_json{{"p50", percentile(l.ms, 0.5)},
                                          {"p99", percentile(l.ms, 0.99)},
                                          {"max", *std::max_element(l.ms.begin(), l.ms.end())}}},
            {"late", l.late},
            {"failed", l.failed},
            {"fallback", l.fallback},
            {"jump_max", {{"p_m", l.jump_p}, {"v_m_s", l.jump_v}, {"a_m_s2", l.jump_a}}}}},
          {"runs", runs}};
}

std::string movingEvalMarkdown(const MovingEval& e) {
  std::string md = fmt::format(
      "Moving object, {} conditions per cell (seed {}); success = complete, 95 % Wilson "
      "intervals:\n\n",
      e.conditions, e.seed);
  md +=
      "| speed [m/s] | open loop | replanned | open loop, with change | replanned, with change |\n";
  md += "|---|---|---|---|---|\n";
  for (double speed : e.speeds) {
    md += fmt::format("| {:.1f} |", speed);
    for (bool change : {false, true})
      for (bool replan : {false, true}) {
        const std::vector<const MovingRun*> runs = cell(e, speed, change, replan);
        const int ok = static_cast<int>(std::count_if(
            runs.begin(), runs.end(), [](const MovingRun* r) { return r->complete; }));
        md += " " + rateText(ok, static_cast<int>(runs.size())) + " |";
      }
    md += "\n";
  }
  const Latency l = latency(e);
  if (!l.ms.empty())
    md += fmt::format(
        "\nReplanning: {} replans, latency p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms; {} late, "
        "{} failed (the previous reference flew on), {} from the prior's fallback; largest jump "
        "at a switch {:.1e} m, {:.1e} m/s, {:.1e} m/s^2.\n",
        l.replans, percentile(l.ms, 0.5), percentile(l.ms, 0.99),
        *std::max_element(l.ms.begin(), l.ms.end()), l.late, l.failed, l.fallback, l.jump_p,
        l.jump_v, l.jump_a);
  return md;
}

}  // namespace talon::experiments
