#include "talon/experiments/cross_task.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/statistics.h"
#include "talon/scene/task.h"

namespace talon::experiments {

namespace {
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

const char* const kMethods[] = {"heuristic", "offline", "online"};

// The member @p key of @p j, or InputError naming the study @p what and the key.
const nlohmann::json& member(const nlohmann::json& j, const std::string& key,
                             const std::string& what) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(fmt::format("cross-task table: the {} record has no '{}'", what, key));
  return j.at(key);
}

// Checks that @p j is an eval init record of @p task with the three methods.
void checkInit(const nlohmann::json& j, const std::string& task, bool flown,
               const std::string& what) {
  const std::string got = member(j, "task", what).get<std::string>();
  if (got != task)
    throw InputError(fmt::format("cross-task table: the {} record is of the task '{}'", what, got));
  for (const char* m : kMethods) {
    const nlohmann::json& r = member(member(j, "methods", what), m, what);
    member(r, "mean_objective", what);
    member(r, "mean_iterations", what);
    if (flown) member(r, "execution", what + " (flown: eval init --fly)");
  }
}

// The paired entry (a, b) of @p list (eval init's "paired_differences" or "paired").
const nlohmann::json* pairOf(const nlohmann::json& j, const char* list, const std::string& a,
                             const std::string& b) {
  if (!j.contains(list)) return nullptr;
  for (const auto& p : j.at(list))
    if (p.at("a") == a && p.at("b") == b) return &p;
  return nullptr;
}

// An ordering of the paper's: "b below a" (sign -1) or "b above a" (sign +1) for a paired
// difference b - a with its interval. It holds when the interval excludes 0 on the paper's
// side, is reversed when it excludes 0 on the other, and is unresolved otherwise.
nlohmann::ordered_json ordering(const std::string& claim, int sign, double mean, double lo,
                                double hi, const std::string& unit) {
  std::string verdict = "unresolved";
  if (std::isfinite(lo) && std::isfinite(hi)) {
    if (sign * lo > 0 && sign * hi > 0) verdict = "holds";
    if (sign * lo < 0 && sign * hi < 0) verdict = "reversed";
  }
  return {{"claim", claim},
          {"difference", mean},
          {"ci95", {lo, hi}},
          {"unit", unit},
          {"verdict", verdict}};
}
}  // namespace

const std::array<PaperCrossTaskRow, 4>& paperCrossTask() {
  static const std::array<PaperCrossTaskRow, 4> rows = {{
      {"heuristic", 5.33, 173.1, 56.10, 226.6},
      {"offline", 2.44, 142.1, 77.80, 158.0},
      {"online", 2.35, 130.7, 77.20, 158.0},
      {"eac", kNone, kNone, 81.40, 146.1},
  }};
  return rows;
}

const PaperCrossTaskRow* paperCrossTaskRow(const std::string& method) {
  for (const PaperCrossTaskRow& r : paperCrossTask())
    if (method == r.method) return &r;
  return nullptr;
}

nlohmann::ordered_json crossTaskJson(const nlohmann::json& gate_init,
                                     const nlohmann::json& throw_init,
                                     const nlohmann::json& throw_select) {
  checkInit(gate_init, "gate", false, "gate eval init");
  checkInit(throw_init, "throw", true, "throw eval init");
  const std::string select_task =
      member(throw_select, "task", "throw eval select").get<std::string>();
  if (select_task != "throw")
    throw InputError(fmt::format(
        "cross-task table: the throw eval select record is of the task '{}'", select_task));
  const auto gate_events = scene::taskEventNames(scene::TaskKind::kGate);
  const auto throw_events = scene::taskEventNames(scene::TaskKind::kThrow);

  nlohmann::ordered_json out;
  out["paper"] = nlohmann::ordered_json::array();
  for (const PaperCrossTaskRow& r : paperCrossTask()) {
    auto value = [](double v) {
      return std::isnan(v) ? nlohmann::ordered_json() : nlohmann::ordered_json(v);
    };
    out["paper"].push_back({{"method", r.method},
                            {"gate_cost_1e4", value(r.gate_cost_1e4)},
                            {"gate_iterations", value(r.gate_iterations)},
                            {"throw_success_percent", value(r.throw_success_percent)},
                            {"throw_iterations", value(r.throw_iterations)}});
  }
  out["gate"] = {{"conditions", gate_init.at("conditions")}, {"seed", gate_init.at("seed")}};
  out["throw"] = {{"conditions", throw_init.at("conditions")}, {"seed", throw_init.at("seed")}};
  for (const char* m : kMethods) {
    const nlohmann::json& g = gate_init.at("methods").at(m);
    nlohmann::ordered_json gm{{"mean_objective", g.at("mean_objective")},
                              {"mean_iterations", g.at("mean_iterations")}};
    // Flown: the gate's success (complete: crossed without touching a bar).
    if (g.contains("execution")) gm["flown_success"] = g.at("execution").at(gate_events[2]);
    out["gate"]["methods"][m] = gm;
    const nlohmann::json& t = throw_init.at("methods").at(m);
    out["throw"]["methods"][m] = {{"success", t.at("execution").at(throw_events[2])},
                                  {"mean_iterations", t.at("mean_iterations")}};
  }
  const nlohmann::json* online = nullptr;
  const nlohmann::json* eac = nullptr;
  for (const auto& r : member(throw_select, "rules", "throw eval select")) {
    if (r.at("rule") == "Online mean") online = &r;
    if (r.at("rule") == "EAC deployed") eac = &r;
  }
  if (online == nullptr || eac == nullptr)
    throw InputError("cross-task table: the throw eval select record lacks the Online or EAC rule");
  const int scenes = throw_select.at("scenes").get<int>();
  out["throw"]["eac"] = {
      {"scenes", scenes},
      {"success", {{"rate", eac->at("complete")}, {"wilson95", eac->at("complete_ci")}}},
      {"online_success",
       {{"rate", online->at("complete")}, {"wilson95", online->at("complete_ci")}}},
      {"mean_iterations_per_scene", eac->at("mean_iterations")},
      {"online_mean_iterations", online->at("mean_iterations")},
      {"mean_calls", eac->at("mean_calls")},
      {"recovered_vs_online", eac->at("recovered_vs_online")},
      {"harmed_vs_online", eac->at("harmed_vs_online")}};

  // The paper's orderings, each judged on a paired interval (same conditions or scenes).
  nlohmann::ordered_json orderings = nlohmann::ordered_json::array();
  for (const char* m : {"offline", "online"})
    if (const nlohmann::json* p = pairOf(gate_init, "paired_differences", "heuristic", m))
      for (const char* what : {"objective", "iterations"}) {
        const nlohmann::json& d = p->at(what);
        orderings.push_back(
            ordering(fmt::format("gate: {} below heuristic in {}", m,
                                 std::string(what) == "objective" ? "cost" : "iterations"),
                     -1, d.at("mean"), d.at("ci95")[0], d.at("ci95")[1],
                     std::string(what) == "objective" ? "J" : "iterations"));
      }
  const int n = throw_init.at("conditions").get<int>();
  for (const char* m : {"offline", "online"}) {
    if (const nlohmann::json* p = pairOf(throw_init, "paired", "heuristic", m)) {
      const MeanInterval d = pairedRateDifference(p->at("only_b_complete").get<int>(),
                                                  p->at("only_a_complete").get<int>(), n);
      orderings.push_back(ordering(fmt::format("throw: {} above heuristic in success", m), +1,
                                   100 * d.mean, 100 * d.ci95.lo, 100 * d.ci95.hi, "pp"));
    }
    if (const nlohmann::json* p = pairOf(throw_init, "paired_differences", "heuristic", m)) {
      const nlohmann::json& d = p->at("iterations");
      orderings.push_back(ordering(fmt::format("throw: {} below heuristic in iterations", m), -1,
                                   d.at("mean"), d.at("ci95")[0], d.at("ci95")[1], "iterations"));
    }
  }
  const MeanInterval d = pairedRateDifference(eac->at("recovered_vs_online").get<int>(),
                                              eac->at("harmed_vs_online").get<int>(), scenes);
  orderings.push_back(ordering("throw: EAC above online in success", +1, 100 * d.mean,
                               100 * d.ci95.lo, 100 * d.ci95.hi, "pp"));
  // Iterations per scene: the record keeps the means only (no paired interval).
  const double di =
      eac->at("mean_iterations").get<double>() - online->at("mean_iterations").get<double>();
  nlohmann::ordered_json it = ordering("throw: EAC below online in iterations", -1, di, kNone,
                                       kNone, "iterations per scene");
  it["verdict"] = di < 0 ? "holds (means)" : "reversed (means)";
  orderings.push_back(it);
  out["orderings"] = orderings;
  return out;
}

namespace {
std::string meanCell(const nlohmann::json& m, int digits) {
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", m.at("mean").get<double>(), digits,
                     m.at("ci95")[0].get<double>(), digits, m.at("ci95")[1].get<double>(), digits);
}
std::string rateCell(const nlohmann::json& r) {
  return fmt::format("{:.2f} % [{:.2f}, {:.2f}]", 100 * r.at("rate").get<double>(),
                     100 * r.at("wilson95")[0].get<double>(),
                     100 * r.at("wilson95")[1].get<double>());
}
std::string paperCell(const nlohmann::json& v, const char* format) {
  return v.is_null() ? std::string("-") : fmt::format(format, v.get<double>());
}
}  // namespace

std::string crossTaskMarkdown(const nlohmann::ordered_json& j) {
  std::string md = fmt::format(
      "Tilted Gate: {} conditions (seed {}); Throw: {} conditions (seed {}), EAC on {} scenes. "
      "Means and rates with 95 % intervals; J is our objective (jerk energy + rho T + "
      "penalties), not the paper's cost scale.\n\n"
      "| method | gate J | paper cost (x1e4) | gate iterations | paper | gate flown success | "
      "throw success | paper | throw iterations | paper |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n",
      j["gate"]["conditions"].get<int>(), j["gate"]["seed"].get<std::uint64_t>(),
      j["throw"]["conditions"].get<int>(), j["throw"]["seed"].get<std::uint64_t>(),
      j["throw"]["eac"]["scenes"].get<int>());
  for (std::size_t i = 0; i < j["paper"].size(); ++i) {
    const auto& p = j["paper"][i];
    const std::string m = p["method"].get<std::string>();
    if (m == "eac") {
      const auto& e = j["throw"]["eac"];
      md += fmt::format(
          "| eac | - | - | - | - | - | {} | {} | {:.1f} per scene ({:.2f} calls) | {} |\n",
          rateCell(e["success"]), paperCell(p["throw_success_percent"], "{:.2f} %"),
          e["mean_iterations_per_scene"].get<double>(), e["mean_calls"].get<double>(),
          paperCell(p["throw_iterations"], "{:.1f}"));
      continue;
    }
    const auto& g = j["gate"]["methods"][m];
    const auto& t = j["throw"]["methods"][m];
    md +=
        fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", m,
                    meanCell(g["mean_objective"], 1), paperCell(p["gate_cost_1e4"], "{:.2f}"),
                    meanCell(g["mean_iterations"], 1), paperCell(p["gate_iterations"], "{:.1f}"),
                    g.contains("flown_success") ? rateCell(g["flown_success"]) : "(not flown)",
                    rateCell(t["success"]), paperCell(p["throw_success_percent"], "{:.2f} %"),
                    meanCell(t["mean_iterations"], 1), paperCell(p["throw_iterations"], "{:.1f}"));
  }
  md +=
      "\nThe paper's orderings, each on a paired difference (method minus its reference on "
      "the same conditions or scenes; holds = its 95 % interval excludes 0 on the paper's "
      "side):\n\n| ordering | difference | 95 % interval | here |\n|---|---|---|---|\n";
  for (const auto& o : j["orderings"]) {
    const double lo = o["ci95"][0].is_number() ? o["ci95"][0].get<double>() : kNone;
    const double hi = o["ci95"][1].is_number() ? o["ci95"][1].get<double>() : kNone;
    md += fmt::format("| {} | {:+.2f} {} | {} | {} |\n", o["claim"].get<std::string>(),
                      o["difference"].get<double>(), o["unit"].get<std::string>(),
                      std::isfinite(lo) ? fmt::format("[{:+.2f}, {:+.2f}]", lo, hi) : "-",
                      o["verdict"].get<std::string>());
  }
  return md;
}

Evaluation evalCrossTask(const CrossTaskFiles& files) {
  auto record = [](const std::string& path, const char* what) {
    const std::string text = readFile(path);  // InputError when unreadable
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception&) {
      throw InputError(fmt::format("{} {}: not a JSON record", what, path));
    }
  };
  const nlohmann::json gate = record(files.gate_init, "--gate");
  const nlohmann::json ball = record(files.throw_init, "--throw");
  const nlohmann::json select = record(files.throw_select, "--select");
  nlohmann::ordered_json j;
  std::string md;
  try {
    j = crossTaskJson(gate, ball, select);
    md = crossTaskMarkdown(j);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(
        fmt::format("cross-task table: a record lacks a study's field ({})", error.what()));
  }
  j["inputs"] = {{"gate_init", files.gate_init},
                 {"throw_init", files.throw_init},
                 {"throw_select", files.throw_select}};
  return {j, md, "plot_cross_task.py"};
}

}  // namespace talon::experiments
