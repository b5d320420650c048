#include "talon/experiments/mission_eval.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/experiments/rates.h"

namespace talon::experiments {

const PaperMission* paperMission(const std::string& name) {
  static const PaperMission collect{8, 68.84, 0.04}, cycle{12, 72.48, 0.04};
  if (name == "collect-the-boxes") return &collect;
  if (name == "cycle-grasp") return &cycle;
  return nullptr;
}

MissionEval evalMission(const mission::Mission& mission, const mission::MissionFiles& files,
                        std::uint64_t seed, int runs, int threads,
                        std::function<void(int, int)> progress) {
  MissionEval e;
  e.name = mission.name;
  e.source = mission.source;
  e.seed = seed;
  e.runs = runs;
  e.reports.resize(runs);
  ProgressTicker ticker(runs, std::move(progress));
  parallelFor(
      runs, threads, [] { return 0; },
      [&](int&, int i) {
        e.reports[i] = mission::flyMission(mission, files, seed + static_cast<std::uint64_t>(i));
        ticker.tick();
      });
  return e;
}

namespace {

// What the table and the document summarize.
struct Summary {
  int legs_total = 0, legs_flown = 0, legs_succeeded = 0, missions = 0;
  std::vector<double> grasp_offsets, place_offsets, flight_s, planning_ms;
  std::map<std::string, int> failures;  // "leg K (kind object): failure" -> runs
};

Summary summarize(const MissionEval& e) {
  Summary s;
  for (const mission::MissionReport& r : e.reports) {
    s.legs_total += r.legs_total;
    s.missions += r.success();
    if (r.success()) s.flight_s.push_back(r.flight_s);
    for (const mission::LegReport& l : r.legs) {
      ++s.legs_flown;
      s.planning_ms.push_back(l.planning_ms);
      if (l.success) {
        ++s.legs_succeeded;
        (l.kind == mission::LegKind::kGrasp ? s.grasp_offsets : s.place_offsets)
            .push_back(l.offset_m);
      } else {
        ++s.failures[fmt::format("leg {} ({} {}): {}", l.leg + 1, enumName(l.kind), l.object,
                                 l.failure)];
      }
    }
  }
  return s;
}

nlohmann::ordered_json spreadJson(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  return {{"n", v.size()},
          {"p50", percentile(v, 0.5)},
          {"p90", percentile(v, 0.9)},
          {"max", *std::max_element(v.begin(), v.end())}};
}

}  // namespace

nlohmann::ordered_json missionEvalJson(const MissionEval& e) {
  const Summary s = summarize(e);
  const MeanInterval t = meanInterval(s.flight_s);
  nlohmann::ordered_json failures = nlohmann::ordered_json::object();
  for (const auto& [what, n] : s.failures)
    failures[what] = n;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const mission::MissionReport& r : e.reports)
    runs.push_back(mission::missionJson(r));
  nlohmann::ordered_json doc = {
      {"format", "talon-eval-mission"},
      {"mission", e.name},
      {"source", e.source},
      {"seed", e.seed},
      {"runs", e.runs},
      {"legs_succeeded", rateJson(s.legs_succeeded, s.legs_total)},
      {"legs_succeeded_of_flown", rateJson(s.legs_succeeded, s.legs_flown)},
      {"missions_completed", rateJson(s.missions, e.runs)},
      {"grasp_offset_m", spreadJson(s.grasp_offsets)},
      {"place_offset_m", spreadJson(s.place_offsets)},
      {"flight_s_completed", s.flight_s.empty()
                                 ? nlohmann::ordered_json(nullptr)
                                 : nlohmann::ordered_json{{"mean", t.mean},
                                                          {"ci95", {t.ci95.lo, t.ci95.hi}},
                                                          {"n", t.n}}},
      {"planning_ms_per_leg", spreadJson(s.planning_ms)},
      {"failures", failures}};
  if (const PaperMission* p = paperMission(e.name))
    doc["paper"] = {{"legs", p->legs},
                    {"runs", 1},
                    {"flight_s", p->flight_s},
                    {"grasp_offset_max_m", p->offset_max_m}};
  doc["reports"] = runs;
  return doc;
}

std::string missionEvalMarkdown(const MissionEval& e) {
  const Summary s = summarize(e);
  const auto rate = [](int k, int n) {
    const Interval ci = wilson(k, n);
    return fmt::format("{}/{} = {:.1f} % [{:.1f}, {:.1f}]", k, n, n > 0 ? 100.0 * k / n : 0.0,
                       100.0 * ci.lo, 100.0 * ci.hi);
  };
  const auto mm = [](const std::vector<double>& v) {
    return v.empty() ? std::string("-")
                     : fmt::format("{:.1f} / {:.1f} mm", 1e3 * percentile(v, 0.5),
                                   1e3 * *std::max_element(v.begin(), v.end()));
  };
  const PaperMission* p = paperMission(e.name);
  const MeanInterval t = meanInterval(s.flight_s);
  std::string md = fmt::format("{} over {} seeds (from {}):\n\n", e.name, e.runs, e.seed);
  md += "| | here (95 % interval) | paper (one real run) |\n|---|---|---|\n";
  md += fmt::format("| legs succeeded | {} | {} |\n", rate(s.legs_succeeded, s.legs_total),
                    p ? fmt::format("{}/{}", p->legs, p->legs) : "-");
  md += fmt::format("| legs succeeded of those flown | {} | |\n",
                    rate(s.legs_succeeded, s.legs_flown));
  md +=
      fmt::format("| missions completed | {} | {} |\n", rate(s.missions, e.runs), p ? "1/1" : "-");
  md += fmt::format("| grasp offset at touch, p50 / max | {} | {} |\n", mm(s.grasp_offsets),
                    p ? "< 40 mm" : "-");
  md += fmt::format("| placed box from its target, p50 / max | {} | - |\n", mm(s.place_offsets));
  md += fmt::format("| flight time of a completed mission | {} | {} |\n",
                    s.flight_s.empty()
                        ? std::string("-")
                        : fmt::format("{:.2f} s [{:.2f}, {:.2f}]", t.mean, t.ci95.lo, t.ci95.hi),
                    p ? fmt::format("{:.2f} s", p->flight_s) : "-");
  md += fmt::format("| planning per leg, p50 / p90 | {} | - |\n",
                    s.planning_ms.empty()
                        ? std::string("-")
                        : fmt::format("{:.1f} / {:.1f} ms", percentile(s.planning_ms, 0.5),
                                      percentile(s.planning_ms, 0.9)));
  if (!s.failures.empty()) {
    md += "\nFailing legs (runs):\n";
    for (const auto& [what, n] : s.failures)
      md += fmt::format("- {}: {}\n", what, n);
  }
  return md;
}

}  // namespace talon::experiments
