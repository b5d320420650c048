#include "talon/experiments/selection.h"

#include <fmt/format.h>

#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/experiments/cross_task.h"
#include "talon/experiments/execution.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

std::vector<SelectionScene> runSelection(const deploy::Session& session, int scenes,
                                         std::uint64_t seed, int threads,
                                         const std::function<void(int, int)>& progress) {
  const planner::Pipeline& pipeline = session.pipeline();
  const deploy::DeployedPlanner& planner = session.deployed();
  std::vector<SelectionScene> out(scenes);
  ProgressTicker ticker(scenes, progress);
  parallelFor(
      scenes, threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int k) {
        const scene::Condition c = pipeline.sampleCondition(seed, k);
        const deploy::DeployResult r = planner.plan(c, ws, {false, true});
        SelectionScene& s = out[k];
        s.index = k;
        s.deployed = r.accepted;
        s.prior_ms = r.timings.prior_ms;
        for (const deploy::Attempt& a : r.attempts) {
          SelectionCandidate cand;
          cand.planned = a.plan.planned();
          if (cand.planned) {
            cand.passed = a.plan.passed();
            cand.objective = a.plan.optimization.objective;
            cand.score = a.critic.score;
            cand.solve_ms = a.plan.timings.solve_ms;
            cand.iterations = a.plan.optimization.iterations;
            cand.critic_ms = a.critic_ms;
            cand.outcome = session.fly(c, a.plan.optimization.z, k, deploy::kDecided);
          }
          s.candidates.push_back(cand);
        }
        ticker.tick();
      });
  return out;
}

namespace {
struct Rule {
  const char* name;
  double paper;  // complete [%], the paper's Q2 table (the grasp)
  double paper_calls;
};
constexpr Rule kRules[] = {{"Online mean", 95.74, 1.0},
                           {"Cost-first K4", 98.64, 4.0},
                           {"EAC fixed K4", 99.34, 4.0},
                           {"EAC deployed", 99.18, 1.13},
                           {"Oracle K4", 99.60, 4.0}};

// The paper's complete rate [%] and calls of rule @p r under @p task (null where the paper has
// no number: its Q2 table is the grasp's; the throw's are the cross-task table's Online and EAC
// rows, whose calls it does not give).
std::pair<nlohmann::ordered_json, nlohmann::ordered_json> paperOfRule(int r, scene::TaskKind task) {
  if (task == scene::TaskKind::kGrasp) return {kRules[r].paper, kRules[r].paper_calls};
  if (task == scene::TaskKind::kThrow && (r == 0 || r == 3))
    return {paperCrossTaskRow(r == 0 ? "online" : "eac")->throw_success_percent,
            r == 0 ? nlohmann::ordered_json(1.0) : nlohmann::ordered_json()};
  return {nullptr, nullptr};
}

// The paper's EAC-deployed numbers under @p task (its Q1 EAC column for the grasp, the
// cross-task table's for the throw; none for another task).
nlohmann::ordered_json paperOfDeployed(scene::TaskKind task) {
  if (task == scene::TaskKind::kGrasp)
    return {{"complete_percent", 99.06},
            {"online_complete_percent", 96.26},
            {"recovered", 149},
            {"harmed", 9},
            {"mean_calls", 1.1258}};
  if (task == scene::TaskKind::kThrow)
    return {{"complete_percent", paperCrossTaskRow("eac")->throw_success_percent},
            {"online_complete_percent", paperCrossTaskRow("online")->throw_success_percent},
            {"mean_iterations", paperCrossTaskRow("eac")->throw_iterations},
            {"online_mean_iterations", paperCrossTaskRow("online")->throw_iterations}};
  return nullptr;
}

// The candidate rule r executes in scene s (-1: none) and its calls.
int chosen(int rule, const SelectionScene& s, int* calls) {
  const auto& c = s.candidates;
  const int n = static_cast<int>(c.size());
  *calls = n;
  int best = -1;
  switch (rule) {
    case 0:
      *calls = 1;
      return c[0].planned ? 0 : -1;
    case 1:
      for (int i = 0; i < n; ++i)
        if (c[i].planned && (best < 0 || c[i].objective < c[best].objective)) best = i;
      return best;
    case 2: {
      bool any_passed = false;
      for (const auto& x : c)
        any_passed = any_passed || x.passed;
      for (int i = 0; i < n; ++i)
        if (c[i].planned && (c[i].passed || !any_passed) &&
            (best < 0 || c[i].score > c[best].score))
          best = i;
      return best;
    }
    case 3:
      *calls = s.deployed >= 0 ? s.deployed + 1 : n;
      return s.deployed;
    default:
      for (int i = 0; i < n; ++i)
        if (c[i].outcome.complete()) return i;
      return c[0].planned ? 0 : -1;
  }
}

// Optimizer iterations of the first @p calls candidates (the calls a rule used).
int iterationsOf(const SelectionScene& s, int calls) {
  int total = 0;
  for (int i = 0; i < calls && i < static_cast<int>(s.candidates.size()); ++i)
    total += s.candidates[i].iterations;
  return total;
}

double planningMs(int rule, const SelectionScene& s, int calls) {
  double ms = s.prior_ms;
  for (int i = 0; i < calls && i < static_cast<int>(s.candidates.size()); ++i)
    ms += s.candidates[i].solve_ms + (rule >= 2 ? s.candidates[i].critic_ms : 0.0);
  return ms;
}
}  // namespace

nlohmann::ordered_json selectionJson(const std::vector<SelectionScene>& scenes, std::uint64_t seed,
                                     double tau, scene::TaskKind task) {
  const int n = static_cast<int>(scenes.size());
  nlohmann::ordered_json rules = nlohmann::ordered_json::array();
  std::vector<std::vector<int>> pick(5, std::vector<int>(n, -1));
  for (int r = 0; r < 5; ++r) {
    int complete = 0;
    double calls_sum = 0.0, iterations_sum = 0.0;
    std::vector<double> ms;
    for (int k = 0; k < n; ++k) {
      int calls = 0;
      pick[r][k] = chosen(r, scenes[k], &calls);
      if (pick[r][k] >= 0) complete += scenes[k].candidates[pick[r][k]].outcome.complete();
      calls_sum += calls;
      iterations_sum += iterationsOf(scenes[k], calls);
      ms.push_back(planningMs(r, scenes[k], calls));
    }
    int recovered = 0, harmed = 0;  // against the Online nominal, scene by scene
    for (int k = 0; r > 0 && k < n; ++k) {
      const bool base = pick[0][k] >= 0 && scenes[k].candidates[pick[0][k]].outcome.complete();
      const bool mine = pick[r][k] >= 0 && scenes[k].candidates[pick[r][k]].outcome.complete();
      recovered += !base && mine;
      harmed += base && !mine;
    }
    const Interval ci = wilson(complete, n);
    const auto paper = paperOfRule(r, task);
    double mean_ms = 0.0;
    for (double v : ms)
      mean_ms += v / std::max(1, n);
    rules.push_back({{"rule", kRules[r].name},
                     {"complete", static_cast<double>(complete) / std::max(1, n)},
                     {"complete_ci", {ci.lo, ci.hi}},
                     {"mean_calls", calls_sum / std::max(1, n)},
                     {"mean_iterations", iterations_sum / std::max(1, n)},
                     {"mean_planning_ms", mean_ms},
                     {"p90_planning_ms", percentile(ms, 0.9)},
                     {"recovered_vs_online", recovered},
                     {"harmed_vs_online", harmed},
                     {"paper_complete_percent", paper.first},
                     {"paper_calls", paper.second}});
  }
  // Q1: EAC deployed against Online, scene by scene.
  int pass = 0, contact = 0, lift = 0, complete = 0, recovered = 0, harmed = 0;
  int rec_analytical = 0, rec_physical = 0;
  int online_analytical = 0, online_physical = 0, eac_analytical = 0, eac_rejected = 0,
      eac_physical = 0;
  for (int k = 0; k < n; ++k) {
    const SelectionScene& s = scenes[k];
    const SelectionCandidate& o = s.candidates[0];
    const bool online_ok = o.planned && o.outcome.complete();
    if (!online_ok) (o.passed ? online_physical : online_analytical) += 1;
    const int e = pick[3][k];
    const bool eac_ok = e >= 0 && s.candidates[e].outcome.complete();
    if (e >= 0) {
      const sim::Outcome& x = s.candidates[e].outcome;
      pass += s.candidates[e].passed;
      contact += x.events[sim::kContactEvent];
      lift += x.events[sim::kLiftEvent];
      complete += x.complete();
      if (!x.complete()) ++eac_physical;
    } else {
      bool any_passed = false;
      for (const auto& c : s.candidates)
        any_passed = any_passed || c.passed;
      (any_passed ? eac_rejected : eac_analytical) += 1;
    }
    if (!online_ok && eac_ok) {
      ++recovered;
      (o.passed ? rec_physical : rec_analytical) += 1;
    }
    harmed += online_ok && !eac_ok;
  }
  nlohmann::ordered_json per_scene = nlohmann::ordered_json::array();
  for (const SelectionScene& s : scenes) {
    nlohmann::ordered_json cands = nlohmann::ordered_json::array();
    for (const SelectionCandidate& c : s.candidates)
      cands.push_back({{"planned", c.planned},
                       {"passed", c.passed},
                       {"objective", c.objective},
                       {"score", c.score},
                       {"complete", c.outcome.complete()},
                       {"failure", sim::failureName(c.outcome.failure)},
                       {"solve_ms", c.solve_ms},
                       {"iterations", c.iterations},
                       {"critic_ms", c.critic_ms}});
    per_scene.push_back({{"index", s.index},
                         {"deployed", s.deployed},
                         {"prior_ms", s.prior_ms},
                         {"candidates", cands}});
  }
  const double d = std::max(1, n);
  auto rate = [&](int x) {
    const Interval ci = wilson(x, n);
    return nlohmann::ordered_json{{"rate", x / d}, {"ci", {ci.lo, ci.hi}}};
  };
  // The task's events name the first two rates (the grasp's contact and lift); the third is
  // "complete", the task's success, under every task.
  const auto events = scene::taskEventNames(task);
  return {{"scenes", n},
          {"seed", seed},
          {"tau_eac", tau},
          {"task", enumName(task)},
          {"events", {events[0], events[1], events[2]}},
          {"rules", rules},
          {"eac_deployed",
           {{"pass", rate(pass)},
            {events[0], rate(contact)},
            {events[1], rate(lift)},
            {"complete", rate(complete)},
            {"recovered_vs_online", recovered},
            {"recovered_online_analytical", rec_analytical},
            {"recovered_online_physical", rec_physical},
            {"harmed_vs_online", harmed},
            {"online_failures", {{"analytical", online_analytical}, {"physical", online_physical}}},
            {"eac_failures",
             {{"analytical", eac_analytical},
              {"rejected_all", eac_rejected},
              {"physical", eac_physical}}},
            {"paper", paperOfDeployed(task)}}},
          {"per_scene", per_scene}};
}

namespace {
std::string paperNumber(const nlohmann::ordered_json& v, const char* format) {
  return v.is_number() ? fmt::format(format, v.get<double>()) : std::string("-");
}
}  // namespace

std::string selectionMarkdown(const nlohmann::ordered_json& j) {
  std::string md = fmt::format(
      "Candidate coverage and selection on {} fresh scenes (seed {}, simulator seed = scene "
      "index), tau_EAC = {:.4f}:\n\n"
      "| rule | complete | 95 % interval | recovered / harmed vs Online | mean calls | mean / p90 "
      "planning [ms] | paper complete / calls |\n|---|---|---|---|---|---|---|\n",
      j["scenes"].get<int>(), j["seed"].get<std::uint64_t>(), j["tau_eac"].get<double>());
  for (const auto& r : j["rules"])
    md += fmt::format(
        "| {} | {:.2f} % | [{:.2f}, {:.2f}] | {} / {} | {:.3f} | {:.2f} / {:.2f} | {} / {} |\n",
        r["rule"].get<std::string>(), 100 * r["complete"].get<double>(),
        100 * r["complete_ci"][0].get<double>(), 100 * r["complete_ci"][1].get<double>(),
        r["recovered_vs_online"].get<int>(), r["harmed_vs_online"].get<int>(),
        r["mean_calls"].get<double>(), r["mean_planning_ms"].get<double>(),
        r["p90_planning_ms"].get<double>(), paperNumber(r["paper_complete_percent"], "{:.2f} %"),
        paperNumber(r["paper_calls"], "{:.2f}"));
  md += "\nMean optimizer iterations per scene, over the calls each rule used:";
  const char* separator = " ";
  for (const auto& r : j["rules"]) {
    md += fmt::format("{}{} {:.1f}", separator, r["rule"].get<std::string>(),
                      r["mean_iterations"].get<double>());
    separator = "; ";
  }
  md += ".\n";
  const auto& e = j["eac_deployed"];
  auto pct = [&](const char* k) {
    return fmt::format("{:.2f} % [{:.2f}, {:.2f}]", 100 * e[k]["rate"].get<double>(),
                       100 * e[k]["ci"][0].get<double>(), 100 * e[k]["ci"][1].get<double>());
  };
  md += fmt::format(
      "\nEAC deployed: pass {}, {} {}, {} {}, {} {}; against Online: {} "
      "recovered ({} from an Online analytical failure, {} from a physical one), {} harmed. "
      "Failures left: Online {} analytical + {} physical; EAC {} analytical + {} with no "
      "candidate reaching tau_EAC + {} physical.\n",
      pct("pass"), j["events"][0].get<std::string>(),
      pct(j["events"][0].get<std::string>().c_str()), j["events"][1].get<std::string>(),
      pct(j["events"][1].get<std::string>().c_str()),
      j["events"][2] == "complete" ? std::string("complete")
                                   : "complete (" + j["events"][2].get<std::string>() + ")",
      pct("complete"), e["recovered_vs_online"].get<int>(),
      e["recovered_online_analytical"].get<int>(), e["recovered_online_physical"].get<int>(),
      e["harmed_vs_online"].get<int>(), e["online_failures"]["analytical"].get<int>(),
      e["online_failures"]["physical"].get<int>(), e["eac_failures"]["analytical"].get<int>(),
      e["eac_failures"]["rejected_all"].get<int>(), e["eac_failures"]["physical"].get<int>());
  return md;
}

}  // namespace talon::experiments
