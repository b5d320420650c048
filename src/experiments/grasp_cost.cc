#include "talon/experiments/grasp_cost.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/experiments/execution.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

namespace {
double logSigmoid(double x) {
  return x >= 0.0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x));
}

GraspCostRun runOne(const deploy::Session& session, critic::GraspCostKind kind,
                    const planner::InitResult& guess, const scene::Condition& c, int k,
                    opt::Workspace& ws) {
  const planner::Pipeline& pipeline = session.pipeline(kind);
  const critic::EacGraspCost& cost = *session.learnedCost();
  GraspCostRun r;
  const planner::PlanResult plan = pipeline.planFrom(c, guess, ws, {false});
  r.planned = plan.planned() && plan.optimization.status != opt::SolveStatus::kInvalidInput;
  if (!r.planned) {
    r.outcome.detail = plan.init.ok ? plan.optimization.message : plan.init.message;
    return r;
  }
  r.passed = plan.passed();
  r.solve_ms = plan.timings.solve_ms;
  r.iterations = plan.optimization.iterations;
  r.grasp = plan.optimization.grasp;
  traj::MincoS3 minco;
  pipeline.model().buildTrajectory(c, plan.optimization.z, &minco);
  const critic::CriticEvaluation e =
      critic::judgeTrajectory(cost.critic(), session.criticSettings().score, cost.featureMap(), c,
                              plan.optimization.z, &minco, false, &r.features);
  for (int h = 0; h < critic::kHeads; ++h)
    r.scores[h] = logSigmoid(e.conservative[h]);
  r.score = e.score;
  r.outcome = session.fly(c, plan.optimization.z, k, deploy::kDecided);
  return r;
}
}  // namespace

std::vector<GraspCostScene> runGraspCost(const deploy::Session& session,
                                         const planner::Initializer& init, int scenes,
                                         std::uint64_t seed, int threads,
                                         const std::function<void(int, int)>& progress) {
  const planner::Pipeline& pipeline = session.pipeline();
  session.pipeline(critic::GraspCostKind::kEac);  // loaded before the threads start
  std::vector<GraspCostScene> out(scenes);
  ProgressTicker ticker(scenes, progress);
  parallelFor(
      scenes, threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int k) {
        const scene::Condition c = pipeline.sampleCondition(seed, k);
        const planner::InitResult guess = init.initialize(c);
        GraspCostScene& s = out[k];
        s.index = k;
        s.pvo = runOne(session, critic::GraspCostKind::kPvo, guess, c, k, ws);
        s.eac = runOne(session, critic::GraspCostKind::kEac, guess, c, k, ws);
        ticker.tick();
      });
  return out;
}

std::vector<std::string> featureGroups(const critic::FeatureLayout& f, std::vector<int>* group_of) {
  std::vector<std::string> names = {"platform waypoints", "arm waypoints", "segment durations",
                                    "log T and t_g / T", "grasp-point distance"};
  const char* blocks[3] = {"pre", "grasp", "post"};
  const char* parts[5] = {"platform position", "platform velocity", "platform acceleration",
                          "arm position", "arm velocity"};
  for (const char* b : blocks)
    for (const char* p : parts)
      names.push_back(fmt::format("{}: {}", b, p));
  group_of->assign(f.size(), -1);
  const int pieces = (f.z_size + 6) / 7;  // |z| = 6 (M - 1) + M
  const int waypoint_entries = 6 * (pieces - 1);
  for (int k = 0; k < f.z_size; ++k) {
    const int idx = f.z() + k;
    if (k < waypoint_entries)
      (*group_of)[idx] = (k % 6) < 3 ? 0 : 1;
    else
      (*group_of)[idx] = 2;
  }
  (*group_of)[f.eta()] = 3;
  (*group_of)[f.eta() + 1] = 3;
  (*group_of)[f.eta() + 2] = 4;
  for (int b = 0; b < 3; ++b)
    for (int e = 0; e < critic::FeatureLayout::kDescriptor; ++e)
      (*group_of)[f.phi(b) + e] = 5 + 5 * b + e / 3;
  return names;
}

VecX scoreAttribution(const critic::Critic& critic, const critic::ScoreSettings& score,
                      const VecX& from, const VecX& to, int steps) {
  TALON_DEMAND(from.size() == to.size() && steps >= 1, "scoreAttribution: bad input");
  const VecX delta = to - from;
  VecX sum = VecX::Zero(from.size());
  for (int i = 0; i < steps; ++i) {
    const double a = (i + 0.5) / steps;
    sum -= critic.evaluate(from + a * delta, score, true).energy_gradient;  // ds = -dE
  }
  return sum.cwiseProduct(delta) / steps;
}

namespace {
constexpr double kPaperPvo = 96.86, kPaperEac = 98.96;

double median(std::vector<double> v) {
  return v.empty() ? 0.0 : percentile(std::move(v), 0.5);
}

nlohmann::ordered_json runSummary(const std::vector<GraspCostScene>& scenes, bool eac) {
  const int n = static_cast<int>(scenes.size());
  int passed = 0, contact = 0, lift = 0, complete = 0, passed_complete = 0, planned = 0;
  double predicted = 0.0;  // mean conservative p(complete) of the critic
  std::vector<double> ms, it, pos, vel, tilt;
  std::map<std::string, int> failures;
  for (const GraspCostScene& s : scenes) {
    const GraspCostRun& r = eac ? s.eac : s.pvo;
    passed += r.passed;
    contact += r.outcome.events[sim::kContactEvent];
    lift += r.outcome.events[sim::kLiftEvent];
    complete += r.outcome.complete();
    passed_complete += r.passed && r.outcome.complete();
    if (r.planned) {
      ++planned;
      predicted += std::exp(r.scores[2]);
      ms.push_back(r.solve_ms);
      it.push_back(r.iterations);
      pos.push_back(1e3 * r.grasp.position_m);
      vel.push_back(r.grasp.velocity_m_s);
      tilt.push_back(r.grasp.thrust_direction_deg);
    }
    if (!r.outcome.complete())
      ++failures[r.planned ? sim::failureName(r.outcome.failure) : "not planned"];
  }
  auto rate = [&](int x) {
    const Interval ci = wilson(x, n);
    return nlohmann::ordered_json{{"rate", static_cast<double>(x) / std::max(1, n)},
                                  {"ci", {ci.lo, ci.hi}}};
  };
  nlohmann::ordered_json f = nlohmann::ordered_json::object();
  for (const auto& [k, v] : failures)
    f[k] = v;
  return {{"pass", rate(passed)},
          {"contact", rate(contact)},
          {"lift", rate(lift)},
          {"complete", rate(complete)},
          {"passed_and_complete", rate(passed_complete)},
          {"critic_predicted_complete", planned > 0 ? predicted / planned : 0.0},
          {"median_solve_ms", median(ms)},
          {"median_iterations", median(it)},
          {"median_grasp_errors",
           {{"position_mm", median(pos)},
            {"velocity_m_s", median(vel)},
            {"thrust_direction_deg", median(tilt)}}},
          {"failures", f}};
}
}  // namespace

nlohmann::ordered_json graspCostJson(const std::vector<GraspCostScene>& scenes,
                                     const critic::EacGraspCost& cost,
                                     const critic::ScoreSettings& score, std::uint64_t seed) {
  const int n = static_cast<int>(scenes.size());
  std::vector<int> group_of;
  const std::vector<std::string> groups = featureGroups(cost.featureMap().layout(), &group_of);
  // Paired classes: recoveries by the PVO failure, and harms.
  struct Class {
    int count = 0;
    Vec3 pvo_scores = Vec3::Zero(), eac_scores = Vec3::Zero();
    VecX contribution;
    double score_change = 0.0;
  };
  std::map<std::string, Class> classes;
  int recovered = 0, harmed = 0;
  for (const GraspCostScene& s : scenes) {
    const bool a = s.pvo.outcome.complete(), b = s.eac.outcome.complete();
    if (a == b || !s.pvo.planned || !s.eac.planned) {
      recovered += !a && b;
      harmed += a && !b;
      continue;
    }
    std::string name;
    if (!a) {
      ++recovered;
      const sim::Failure f = s.pvo.outcome.failure;
      name = f == sim::Failure::kNoContact || f == sim::Failure::kDropped ||
                     f == sim::Failure::kPushedObject || f == sim::Failure::kNotLifted
                 ? std::string("recovered from ") + sim::failureName(f)
                 : "recovered from other failures";
    } else {
      ++harmed;
      name = "harmed";
    }
    Class& c = classes[name];
    if (c.contribution.size() == 0) c.contribution = VecX::Zero(static_cast<int>(groups.size()));
    ++c.count;
    c.pvo_scores += s.pvo.scores;
    c.eac_scores += s.eac.scores;
    c.score_change += s.eac.score - s.pvo.score;
    const VecX attr = scoreAttribution(cost.critic(), score, s.pvo.features, s.eac.features);
    for (int k = 0; k < attr.size(); ++k)
      if (group_of[k] >= 0) c.contribution[group_of[k]] += attr[k];
  }
  nlohmann::ordered_json cls = nlohmann::ordered_json::array();
  for (auto& [name, c] : classes) {
    const double d = c.count;
    nlohmann::ordered_json contrib = nlohmann::ordered_json::object();
    for (std::size_t g = 0; g < groups.size(); ++g)
      contrib[groups[g]] = c.contribution[static_cast<int>(g)] / d;
    cls.push_back({{"class", name},
                   {"scenes", c.count},
                   {"pvo_scores", {c.pvo_scores[0] / d, c.pvo_scores[1] / d, c.pvo_scores[2] / d}},
                   {"eac_scores", {c.eac_scores[0] / d, c.eac_scores[1] / d, c.eac_scores[2] / d}},
                   {"mean_score_change", c.score_change / d},
                   {"mean_contribution", contrib}});
  }
  nlohmann::ordered_json per_scene = nlohmann::ordered_json::array();
  for (const GraspCostScene& s : scenes) {
    auto rec = [](const GraspCostRun& r) {
      return nlohmann::ordered_json{
          {"passed", r.passed},
          {"complete", r.outcome.complete()},
          {"planned", r.planned},
          {"failure", r.planned ? sim::failureName(r.outcome.failure) : "not planned"},
          {"solve_ms", r.solve_ms},
          {"iterations", r.iterations},
          {"score", r.score},
          {"scores", {r.scores[0], r.scores[1], r.scores[2]}}};
    };
    per_scene.push_back({{"index", s.index}, {"pvo", rec(s.pvo)}, {"eac", rec(s.eac)}});
  }
  const critic::CostSettings& cs = cost.settings();
  return {{"scenes", n},
          {"seed", seed},
          {"cost",
           {{"lambda_eac", cs.lambda_eac},
            {"lambda_support", cs.lambda_support},
            {"support_sigmas", cs.support_sigmas}}},
          {"pvo", runSummary(scenes, false)},
          {"eac", runSummary(scenes, true)},
          {"recovered", recovered},
          {"harmed", harmed},
          {"classes", cls},
          {"paper",
           {{"pvo_complete_percent", kPaperPvo},
            {"eac_complete_percent", kPaperEac},
            {"recovered", 124},
            {"harmed", 19},
            {"median_solve_ms", {49.79, 36.42}},
            {"median_iterations", {137, 113}}}},
          {"per_scene", per_scene}};
}

std::string graspCostMarkdown(const nlohmann::ordered_json& j) {
  auto pct = [](const nlohmann::ordered_json& r) {
    return fmt::format("{:.2f} % [{:.2f}, {:.2f}]", 100 * r["rate"].get<double>(),
                       100 * r["ci"][0].get<double>(), 100 * r["ci"][1].get<double>());
  };
  auto errors = [](const nlohmann::ordered_json& r) {
    const auto& g = r["median_grasp_errors"];
    return fmt::format("{:.1f}, {:.3f}, {:.2f}", g["position_mm"].get<double>(),
                       g["velocity_m_s"].get<double>(), g["thrust_direction_deg"].get<double>());
  };
  const auto& p = j["pvo"];
  const auto& e = j["eac"];
  std::string md = fmt::format(
      "PVO vs EAC grasping cost from the same Online initialization on {} fresh scenes (seed {}, "
      "simulator seed = scene index; lambda_EAC {}, lambda_support {}, support {} sigma):\n\n"
      "| cost | complete | passes (generic requirements) | passed and complete | median "
      "solve [ms] | median iterations | median grasp errors (mm, m/s, deg) | paper complete / ms / "
      "iterations |\n"
      "|---|---|---|---|---|---|---|---|\n"
      "| PVO | {} | {} | {} | {:.2f} | {:.0f} | {} | 96.86 % / 49.79 / 137 |\n"
      "| EAC cost | {} | {} | {} | {:.2f} | {:.0f} | {} | 98.96 % / 36.42 / 113 |\n\n"
      "Paired: {} recovered, {} harmed (paper 124 / 19).\n",
      j["scenes"].get<int>(), j["seed"].get<std::uint64_t>(), j["cost"]["lambda_eac"].get<double>(),
      j["cost"]["lambda_support"].get<double>(), j["cost"]["support_sigmas"].get<double>(),
      pct(p["complete"]), pct(p["pass"]), pct(p["passed_and_complete"]),
      p["median_solve_ms"].get<double>(), p["median_iterations"].get<double>(), errors(p),
      pct(e["complete"]), pct(e["pass"]), pct(e["passed_and_complete"]),
      e["median_solve_ms"].get<double>(), e["median_iterations"].get<double>(), errors(e),
      j["recovered"].get<int>(), j["harmed"].get<int>());
  md += fmt::format(
      "\nThe frozen critic's mean conservative p(complete) of the trajectories against their flown "
      "complete rate: PVO {:.1f} % predicted / {:.1f} % flown, EAC cost {:.1f} % / {:.1f} %.\n",
      100 * p["critic_predicted_complete"].get<double>(), 100 * p["complete"]["rate"].get<double>(),
      100 * e["critic_predicted_complete"].get<double>(),
      100 * e["complete"]["rate"].get<double>());
  md += "\nFailures (PVO / EAC cost): ";
  std::map<std::string, std::pair<int, int>> f;
  for (const auto& [k, v] : p["failures"].items())
    f[k].first = v.get<int>();
  for (const auto& [k, v] : e["failures"].items())
    f[k].second = v.get<int>();
  bool first = true;
  for (const auto& [k, v] : f) {
    md += fmt::format("{}{} {} / {}", first ? "" : ", ", k, v.first, v.second);
    first = false;
  }
  md +=
      ".\n\nScores log sigmoid(l~) under the same frozen critic, PVO -> EAC cost (contact, lift, "
      "complete), and the largest feature-group contributions to the score change:\n\n"
      "| class | scenes | contact | lift | complete | score change | top contributions |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const auto& c : j["classes"]) {
    std::vector<std::pair<double, std::string>> top;
    for (const auto& [k, v] : c["mean_contribution"].items())
      top.emplace_back(v.get<double>(), k);
    std::sort(top.begin(), top.end(),
              [](const auto& a, const auto& b) { return std::abs(a.first) > std::abs(b.first); });
    std::string t;
    for (std::size_t i = 0; i < top.size() && i < 3; ++i)
      t += fmt::format("{}{} {:+.2f}", i ? ", " : "", top[i].second, top[i].first);
    md += fmt::format(
        "| {} | {} | {:.3f} -> {:.3f} | {:.3f} -> {:.3f} | {:.3f} -> {:.3f} | {:+.3f} | "
        "{} |\n",
        c["class"].get<std::string>(), c["scenes"].get<int>(), c["pvo_scores"][0].get<double>(),
        c["eac_scores"][0].get<double>(), c["pvo_scores"][1].get<double>(),
        c["eac_scores"][1].get<double>(), c["pvo_scores"][2].get<double>(),
        c["eac_scores"][2].get<double>(), c["mean_score_change"].get<double>(), t);
  }
  return md;
}

}  // namespace talon::experiments
