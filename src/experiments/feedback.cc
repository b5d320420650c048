#include "talon/experiments/feedback.h"

#include <fmt/format.h>

#include <map>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/experiments/execution.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

learn::ExecutionGate executionGate(const deploy::Session& session, bool recovery_only) {
  learn::ExecutionGate gate;
  Checksum flown;
  flown.add(readFile(session.files().sim));
  flown.add(readFile(session.files().planner.scene));
  gate.name = "execution " + flown.hex();
  gate.recovery_only = recovery_only;
  session.simulator();  // compiled once, before the evolution's threads fly
  gate.accept = [&session](const scene::Condition& c, const VecX& z, std::uint64_t stream) {
    return session.fly(c, z, kGateSeeds | stream, deploy::kDecided).complete();
  };
  return gate;
}

namespace {
FeedbackRun fly(const deploy::Session& session, const planner::PlanResult& plan, int calls, int k) {
  FeedbackRun r;
  r.calls = calls;
  r.planned = plan.planned() && plan.optimization.status != opt::SolveStatus::kInvalidInput;
  if (!r.planned) {
    r.failure = "not planned";
    return r;
  }
  r.passed = plan.passed();
  const sim::Outcome o = session.fly(plan, k, deploy::kDecided);
  r.complete = o.complete();
  r.failure = sim::failureName(o.failure);
  return r;
}
}  // namespace

FeedbackScenes runFeedback(
    const deploy::Session& session,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& designs, bool eac,
    int scenes, std::uint64_t seed, int threads, const std::function<void(int, int)>& progress) {
  TALON_DEMAND(!designs.empty(), "runFeedback: no design");
  const planner::Pipeline& pipeline = session.pipeline();
  FeedbackScenes out;
  for (const auto& d : designs)
    out.designs.push_back(d.first);
  if (eac) out.designs.push_back("EAC deployed");
  out.runs.assign(out.designs.size(), std::vector<FeedbackRun>(scenes));
  ProgressTicker ticker(scenes, progress);
  parallelFor(
      scenes, threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int k) {
        const scene::Condition c = pipeline.sampleCondition(seed, k);
        for (std::size_t d = 0; d < designs.size(); ++d)
          out.runs[d][k] =
              fly(session, pipeline.plan(c, *designs[d].second, ws, nullptr, {false}), 1, k);
        if (eac) {
          const deploy::DeployResult r = session.deployed().plan(c, ws, {false, false});
          FeedbackRun run;
          if (r.ok()) {
            run = fly(session, r.chosen().plan, r.calls(), k);
          } else {
            run.calls = r.calls();
            run.planned = true;
            run.failure = "none accepted";
          }
          out.runs.back()[k] = run;
        }
        ticker.tick();
      });
  return out;
}

namespace {
// The paper's Q3 table: success [%], change [pp], calls, recovered analytical / physical, harmed.
struct PaperRow {
  const char* name;
  double success, delta, calls;
  int recovered, harmed;
};
constexpr PaperRow kPaper[] = {{"gsd", 95.92, 0.14, 1.00, 112, 105},
                               {"rir", 95.78, 0.00, 1.00, -1, -1},
                               {"egje", 93.94, -1.84, 1.00, 125, 217},
                               {"EAC deployed", 99.18, 3.40, 1.13, 176, 4}};
}  // namespace

nlohmann::ordered_json feedbackJson(const FeedbackScenes& s, std::uint64_t seed) {
  const int n = s.runs.empty() ? 0 : static_cast<int>(s.runs[0].size());
  const std::vector<FeedbackRun>& ref = s.runs[0];
  int ref_complete = 0;
  for (const FeedbackRun& r : ref)
    ref_complete += r.complete;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (std::size_t d = 0; d < s.designs.size(); ++d) {
    int complete = 0, passed = 0, rec_a = 0, rec_p = 0, harmed = 0;
    double calls = 0.0;
    std::map<std::string, int> failures;
    for (int k = 0; k < n; ++k) {
      const FeedbackRun& r = s.runs[d][k];
      complete += r.complete;
      passed += r.passed;
      calls += r.calls;
      if (!r.complete) ++failures[r.failure];
      if (!ref[k].complete && r.complete) (ref[k].passed ? rec_p : rec_a) += 1;
      harmed += ref[k].complete && !r.complete;
    }
    const Interval ci = wilson(complete, n);
    nlohmann::ordered_json f = nlohmann::ordered_json::object();
    for (const auto& [k, v] : failures)
      f[k] = v;
    nlohmann::ordered_json row = {{"design", s.designs[d]},
                                  {"complete", static_cast<double>(complete) / std::max(1, n)},
                                  {"complete_ci", {ci.lo, ci.hi}},
                                  {"delta_pp", 100.0 * (complete - ref_complete) / std::max(1, n)},
                                  {"pass", static_cast<double>(passed) / std::max(1, n)},
                                  {"mean_calls", calls / std::max(1, n)},
                                  {"recovered_analytical", rec_a},
                                  {"recovered_physical", rec_p},
                                  {"harmed", harmed},
                                  {"failures", f}};
    for (const PaperRow& p : kPaper)
      if (s.designs[d] == p.name)
        row["paper"] = {{"success_percent", p.success},
                        {"delta_pp", p.delta},
                        {"mean_calls", p.calls},
                        {"recovered", p.recovered},
                        {"harmed", p.harmed}};
    rows.push_back(row);
  }
  return {{"scenes", n},
          {"seed", seed},
          {"reference", s.designs[0]},
          {"paper_online_percent", 95.78},
          {"designs", rows}};
}

std::string feedbackMarkdown(const nlohmann::ordered_json& j) {
  std::string md = fmt::format(
      "Execution feedback placement on {} fresh scenes (seed {}, simulator seed = scene index), "
      "paired against {}:\n\n"
      "| design | complete | 95 % interval | change [pp] | mean calls | recovered (analytical + "
      "physical) | harmed | paper success / change / calls |\n|---|---|---|---|---|---|---|---|\n",
      j["scenes"].get<int>(), j["seed"].get<std::uint64_t>(), j["reference"].get<std::string>());
  for (const auto& r : j["designs"]) {
    std::string paper = "-";
    if (r.contains("paper"))
      paper =
          fmt::format("{:.2f} % / {:+.2f} / {:.2f}", r["paper"]["success_percent"].get<double>(),
                      r["paper"]["delta_pp"].get<double>(), r["paper"]["mean_calls"].get<double>());
    md +=
        fmt::format("| {} | {:.2f} % | [{:.2f}, {:.2f}] | {:+.2f} | {:.2f} | {} + {} | {} | {} |\n",
                    r["design"].get<std::string>(), 100 * r["complete"].get<double>(),
                    100 * r["complete_ci"][0].get<double>(),
                    100 * r["complete_ci"][1].get<double>(), r["delta_pp"].get<double>(),
                    r["mean_calls"].get<double>(), r["recovered_analytical"].get<int>(),
                    r["recovered_physical"].get<int>(), r["harmed"].get<int>(), paper);
  }
  return md;
}

}  // namespace talon::experiments
