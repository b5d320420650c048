// The cross-task table is composed from the records of the three studies it names: its cells
// are theirs, its verdicts follow the paired intervals, and a record of another study, another
// task or not flown is refused.
#include "talon/experiments/cross_task.h"

#include <gtest/gtest.h>

#include "talon/core/error.h"
#include "talon/experiments/evaluation.h"

namespace talon::experiments {
namespace {

struct Records {
  nlohmann::json gate, throw_init, throw_select;
};

// The three studies on a few conditions, from the shipped gate and throw models.
const Records& records() {
  static const Records r = [] {
    EvalRequest request(6, 900);
    request.threads = 2;
    const deploy::Session gate(deploy::SessionFiles::forTask(scene::TaskKind::kGate));
    const deploy::Session ball(deploy::SessionFiles::forTask(scene::TaskKind::kThrow));
    const std::vector<std::string> methods = {"heuristic", "offline", "online"};
    const auto offline = [](scene::TaskKind t) { return deploy::defaultOfflinePriorOf(t); };
    Records out;
    out.gate = nlohmann::json::parse(
        evalInit(gate, request, methods, offline(scene::TaskKind::kGate), true).json.dump());
    out.throw_init = nlohmann::json::parse(
        evalInit(ball, request, methods, offline(scene::TaskKind::kThrow), true).json.dump());
    out.throw_select = nlohmann::json::parse(evalSelect(ball, request).json.dump());
    return out;
  }();
  return r;
}

const nlohmann::ordered_json& orderingOf(const nlohmann::ordered_json& j,
                                         const std::string& claim) {
  for (const auto& o : j["orderings"])
    if (o["claim"] == claim) return o;
  ADD_FAILURE() << "no ordering " << claim;
  return j["orderings"][0];
}

TEST(CrossTask, CellsAreTheStudiesNumbers) {
  const Records& r = records();
  const nlohmann::ordered_json j = crossTaskJson(r.gate, r.throw_init, r.throw_select);
  for (const char* m : {"heuristic", "offline", "online"}) {
    EXPECT_EQ(j["gate"]["methods"][m]["mean_objective"]["mean"].get<double>(),
              r.gate["methods"][m]["mean_objective"]["mean"].get<double>());
    EXPECT_EQ(j["gate"]["methods"][m]["flown_success"]["rate"].get<double>(),
              r.gate["methods"][m]["execution"]["complete"]["rate"].get<double>());
    EXPECT_EQ(j["throw"]["methods"][m]["success"]["rate"].get<double>(),
              r.throw_init["methods"][m]["execution"]["retention"]["rate"].get<double>());
  }
  EXPECT_EQ(j["throw"]["eac"]["success"]["rate"].get<double>(),
            r.throw_select["rules"][3]["complete"].get<double>());
  // The paper's rows, "-" (null) where it has none.
  EXPECT_DOUBLE_EQ(j["paper"][0]["gate_cost_1e4"].get<double>(), 5.33);
  EXPECT_TRUE(j["paper"][3]["gate_cost_1e4"].is_null());
  EXPECT_DOUBLE_EQ(j["paper"][3]["throw_success_percent"].get<double>(), 81.40);
  // Every ordering has a verdict and the Markdown names each.
  const std::string md = crossTaskMarkdown(j);
  EXPECT_GE(j["orderings"].size(), 9u);
  for (const auto& o : j["orderings"]) {
    EXPECT_NE(md.find(o["claim"].get<std::string>()), std::string::npos);
    EXPECT_FALSE(o["verdict"].get<std::string>().empty());
  }
  EXPECT_NE(md.find("| eac | - |"), std::string::npos) << md;
}

TEST(CrossTask, VerdictsFollowThePairedIntervals) {
  nlohmann::json gate = records().gate;
  for (auto& p : gate["paired_differences"]) {
    if (p["a"] != "heuristic") continue;
    // Offline clearly below the heuristic in cost, Online clearly above, iterations straddling 0.
    p["objective"]["mean"] = p["b"] == "offline" ? -5.0 : 5.0;
    p["objective"]["ci95"] =
        p["b"] == "offline" ? nlohmann::json{-7.0, -3.0} : nlohmann::json{3.0, 7.0};
    p["iterations"]["mean"] = -1.0;
    p["iterations"]["ci95"] = {-4.0, 2.0};
  }
  nlohmann::json select = records().throw_select;
  const int n = select["scenes"].get<int>();
  select["rules"][3]["recovered_vs_online"] = n;  // every scene recovered: +100 pp
  select["rules"][3]["harmed_vs_online"] = 0;
  const nlohmann::ordered_json j = crossTaskJson(gate, records().throw_init, select);
  EXPECT_EQ(orderingOf(j, "gate: offline below heuristic in cost")["verdict"], "holds");
  EXPECT_EQ(orderingOf(j, "gate: online below heuristic in cost")["verdict"], "reversed");
  EXPECT_EQ(orderingOf(j, "gate: online below heuristic in iterations")["verdict"], "unresolved");
  const auto& eac = orderingOf(j, "throw: EAC above online in success");
  EXPECT_DOUBLE_EQ(eac["difference"].get<double>(), 100.0);
  EXPECT_EQ(eac["verdict"], "holds");

  // A record with its methods in another order holds its pairs the other way round: the
  // verdicts are the same. One without paired outcomes lists the ordering as not measured.
  nlohmann::json swapped = gate;
  for (auto& p : swapped["paired_differences"]) {
    std::swap(p["a"], p["b"]);
    for (const char* what : {"objective", "iterations"}) {
      const double lo = p[what]["ci95"][0], hi = p[what]["ci95"][1];
      p[what]["mean"] = -p[what]["mean"].get<double>();
      p[what]["ci95"] = {-hi, -lo};
    }
  }
  nlohmann::json unpaired = records().throw_init;
  unpaired.erase("paired");
  const nlohmann::ordered_json k = crossTaskJson(swapped, unpaired, select);
  for (const char* claim :
       {"gate: offline below heuristic in cost", "gate: online below heuristic in cost",
        "gate: online below heuristic in iterations"})
    EXPECT_EQ(orderingOf(k, claim)["verdict"], orderingOf(j, claim)["verdict"]) << claim;
  EXPECT_DOUBLE_EQ(orderingOf(k, "gate: offline below heuristic in cost")["difference"], -5.0);
  EXPECT_EQ(
      orderingOf(k, "throw: online above heuristic in success")["verdict"].get<std::string>().rfind(
          "not measured", 0),
      0u);
}

TEST(CrossTask, RefusesAnotherStudysRecord) {
  const Records& r = records();
  // Swapped: the throw's record as the gate's.
  EXPECT_THROW(crossTaskJson(r.throw_init, r.throw_init, r.throw_select), InputError);
  // The throw not flown.
  nlohmann::json unflown = r.throw_init;
  for (auto& [name, m] : unflown["methods"].items())
    m.erase("execution");
  EXPECT_THROW(crossTaskJson(r.gate, unflown, r.throw_select), InputError);
  // A record without its task (written before records named it), a method missing.
  nlohmann::json untasked = r.gate;
  untasked.erase("task");
  EXPECT_THROW(crossTaskJson(untasked, r.throw_init, r.throw_select), InputError);
  nlohmann::json two = r.gate;
  two["methods"].erase("offline");
  EXPECT_THROW(crossTaskJson(two, r.throw_init, r.throw_select), InputError);
  // eval select of the grasp; not an object at all.
  nlohmann::json grasp_select = r.throw_select;
  grasp_select["task"] = "grasp";
  EXPECT_THROW(crossTaskJson(r.gate, r.throw_init, grasp_select), InputError);
  EXPECT_THROW(crossTaskJson(r.gate, r.throw_init, nlohmann::json::array()), InputError);
  // Forged counts and rates: more discordant scenes than scenes, a negative count, a rate
  // outside its interval, a fractional or huge scene count, a negative seed.
  nlohmann::json select = r.throw_select;
  select["rules"][3]["recovered_vs_online"] = 1000;
  EXPECT_THROW(crossTaskJson(r.gate, r.throw_init, select), InputError);
  nlohmann::json ball = r.throw_init;
  ball["paired"][0]["only_b_complete"] = -7;
  EXPECT_THROW(crossTaskJson(r.gate, ball, r.throw_select), InputError);
  ball = r.throw_init;
  ball["methods"]["online"]["execution"]["retention"]["rate"] = 7.5;
  EXPECT_THROW(crossTaskJson(r.gate, ball, r.throw_select), InputError);
  for (const nlohmann::json& bad : {nlohmann::json(3.7), nlohmann::json(1e20), nlohmann::json(0)}) {
    select = r.throw_select;
    select["scenes"] = bad;
    EXPECT_THROW(crossTaskJson(r.gate, r.throw_init, select), InputError) << bad;
  }
  nlohmann::json seeded = r.gate;
  seeded["seed"] = -3;
  EXPECT_THROW(crossTaskJson(seeded, r.throw_init, r.throw_select), InputError);
}

}  // namespace
}  // namespace talon::experiments
