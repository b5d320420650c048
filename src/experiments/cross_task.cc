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

// A count of @p j at @p key, an integer in [@p lo, @p hi], or InputError naming it.
int countOf(const nlohmann::json& j, const std::string& key, const std::string& what, long lo,
            long hi) {
  const nlohmann::json& v = member(j, key, what);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    throw InputError(
        fmt::format("cross-task table: the {} record's '{}' is not an integer in "
                    "[{}, {}]",
                    what, key, lo, hi));
  return static_cast<int>(v.get<long long>());
}

// Checks that the rate record @p r ({rate, wilson95 | ci}) is a rate in [0, 1] inside its
// interval.
void checkRate(const nlohmann::json& rate, const nlohmann::json& ci, const std::string& what) {
  const bool ok = rate.is_number() && ci.is_array() && ci.size() == 2 && ci[0].is_number() &&
                  ci[1].is_number() && ci[0].get<double>() >= 0.0 &&
                  ci[0].get<double>() <= rate.get<double>() &&
                  rate.get<double>() <= ci[1].get<double>() && ci[1].get<double>() <= 1.0;
  if (!ok)
    throw InputError(
        fmt::format("cross-task table: a rate of the {} record is not in [0, 1] inside its "
                    "interval",
                    what));
}

// The paired entry of methods (@p a, @p b) in @p list (eval init's "paired_differences" or
// "paired"), in either order (@p swapped: it is (b, a)); nullptr when the record has none.
const nlohmann::json* pairOf(const nlohmann::json& j, const char* list, const std::string& a,
                             const std::string& b, bool* swapped) {
  if (!j.contains(list) || !j.at(list).is_array()) return nullptr;
  for (const auto& p : j.at(list)) {
    if (!p.is_object() || !p.contains("a") || !p.contains("b")) continue;
    if (p.at("a") == a && p.at("b") == b) {
      *swapped = false;
      return &p;
    }
    if (p.at("a") == b && p.at("b") == a) {
      *swapped = true;
      return &p;
    }
  }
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
  auto seedOf = [](const nlohmann::json& j, const std::string& what) {
    const nlohmann::json& v = member(j, "seed", what);
    if (!v.is_number_unsigned())
      throw InputError("cross-task table: the " + what +
                       " record's seed is not a non-negative "
                       "integer");
    return v.get<std::uint64_t>();
  };
  out["gate"] = {{"conditions", countOf(gate_init, "conditions", "gate eval init", 1, 100000000)},
                 {"seed", seedOf(gate_init, "gate eval init")}};
  out["throw"] = {
      {"conditions", countOf(throw_init, "conditions", "throw eval init", 1, 100000000)},
      {"seed", seedOf(throw_init, "throw eval init")}};
  for (const char* m : kMethods) {
    const nlohmann::json& g = gate_init.at("methods").at(m);
    nlohmann::ordered_json gm{{"mean_objective", g.at("mean_objective")},
                              {"mean_iterations", g.at("mean_iterations")}};
    // Flown: the gate's success (complete: crossed without touching a bar).
    if (g.contains("execution")) {
      gm["flown_success"] = g.at("execution").at(gate_events[2]);
      checkRate(gm["flown_success"].at("rate"), gm["flown_success"].at("wilson95"),
                "gate eval init");
    }
    out["gate"]["methods"][m] = gm;
    const nlohmann::json& t = throw_init.at("methods").at(m);
    const nlohmann::json& success = t.at("execution").at(throw_events[2]);
    checkRate(success.at("rate"), success.at("wilson95"), "throw eval init");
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
  const int scenes = countOf(throw_select, "scenes", "throw eval select", 1, 100000000);
  checkRate(eac->at("complete"), eac->at("complete_ci"), "throw eval select");
  checkRate(online->at("complete"), online->at("complete_ci"), "throw eval select");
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

  // The paper's orderings, each judged on a paired interval (same conditions or scenes); one
  // the records cannot judge is listed as not measured.
  nlohmann::ordered_json orderings = nlohmann::ordered_json::array();
  auto unmeasured = [&](const std::string& claim, const std::string& why) {
    orderings.push_back({{"claim", claim},
                         {"difference", kNone},
                         {"ci95", {kNone, kNone}},
                         {"unit", ""},
                         {"verdict", "not measured (" + why + ")"}});
  };
  // b minus a of a paired mean difference, its sign turned when the record holds a minus b.
  auto meanOrdering = [&](const nlohmann::json& record, const std::string& task,
                          const std::string& m, const char* what, const char* label,
                          const char* unit) {
    const std::string claim = fmt::format("{}: {} below heuristic in {}", task, m, label);
    bool swapped = false;
    const nlohmann::json* p = pairOf(record, "paired_differences", "heuristic", m, &swapped);
    if (p == nullptr) return unmeasured(claim, "no paired difference in the record");
    const nlohmann::json& d = p->at(what);
    const double f = swapped ? -1.0 : 1.0;
    const double lo = d.at("ci95")[0].get<double>(), hi = d.at("ci95")[1].get<double>();
    orderings.push_back(ordering(claim, -1, f * d.at("mean").get<double>(), swapped ? -hi : lo,
                                 swapped ? -lo : hi, unit));
  };
  for (const char* m : {"offline", "online"}) {
    meanOrdering(gate_init, "gate", m, "objective", "cost", "J");
    meanOrdering(gate_init, "gate", m, "iterations", "iterations", "iterations");
  }
  const int n = countOf(throw_init, "conditions", "throw eval init", 1, 100000000);
  for (const char* m : {"offline", "online"}) {
    const std::string claim = fmt::format("throw: {} above heuristic in success", m);
    bool swapped = false;
    if (const nlohmann::json* p = pairOf(throw_init, "paired", "heuristic", m, &swapped)) {
      const int only_a = countOf(*p, "only_a_complete", "throw eval init", 0, n);
      const int only_b = countOf(*p, "only_b_complete", "throw eval init", 0, n - only_a);
      const MeanInterval d = swapped ? pairedRateDifference(only_a, only_b, n)
                                     : pairedRateDifference(only_b, only_a, n);
      orderings.push_back(
          ordering(claim, +1, 100 * d.mean, 100 * d.ci95.lo, 100 * d.ci95.hi, "pp"));
    } else {
      unmeasured(claim, "no paired outcomes in the record");
    }
    meanOrdering(throw_init, "throw", m, "iterations", "iterations", "iterations");
  }
  const int recovered = countOf(*eac, "recovered_vs_online", "throw eval select", 0, scenes);
  const int harmed = countOf(*eac, "harmed_vs_online", "throw eval select", 0, scenes - recovered);
  const MeanInterval d = pairedRateDifference(recovered, harmed, scenes);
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
