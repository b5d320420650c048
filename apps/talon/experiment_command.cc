#include <algorithm>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"

namespace talon::cli {

namespace {

struct ExperimentOptions {
  deploy::SessionFiles files;
  experiments::EvalRequest request;
  experiments::LandscapeSettings landscape;
  std::string condition = "-1.5,0.0,0.5,1.5,0.0,0.5";
  std::string init = "heuristic";
  std::string counts = "3,5,7";
  std::string out;
  int jobs = 0;
};

// The odd counts of intermediate waypoints of --counts, each once.
std::vector<int> waypointCounts(const std::string& text) {
  if (text.front() == ',' || text.back() == ',' || text.find(",,") != std::string::npos)
    throw InputError("--counts: an empty entry in '" + text + "'");
  std::vector<int> counts;
  for (const std::string& c : splitList(text)) {
    const int n = static_cast<int>(parseInteger(c, "--counts", 1, 31));
    if (std::find(counts.begin(), counts.end(), n) != counts.end())
      throw InputError("--counts: " + c + " is given twice");
    counts.push_back(n);
  }
  return counts;
}

// The study of @p name into OUT/NAME.{json,md,png}.
void runExperiment(const std::string& name, const ExperimentOptions& o) {
  const std::vector<int> counts =
      name == "waypoints" ? waypointCounts(o.counts) : std::vector<int>{};
  const std::string out = o.out + "/" + name + ".json";
  checkEvaluationOutput(out, {});
  const deploy::Session session(o.files);
  const experiments::EvalRequest request = withRun(o.request, o.jobs, name + ":");
  experiments::Evaluation e;
  if (name == "landscape") {
    e = experiments::evalLandscape(session, parseCondition(o.condition, "--condition"), o.landscape,
                                   request.progress);
  } else if (name == "execution") {
    e = experiments::evalExecution(session, request, deploy::InitSpec::parse(o.init));
  } else {
    e = experiments::evalWaypoints(session, request, counts);
    e.json["command"] = invocation();
  }
  writeEvaluation(out, e);
}

}  // namespace

void registerExperimentCommands(CLI::App& app) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's experiments");
  exp->require_subcommand(1);
  auto l = std::make_shared<ExperimentOptions>();
  l->out = "out/landscape";
  CLI::App* land = exp->add_subcommand(
      "landscape", "Local solutions under J^(0)..J^(3) from random initializations");
  addSessionOptions(land, &l->files, kPlannerFiles);
  land->add_option("--inits", l->landscape.initializations, "Random initializations per objective");
  land->add_option("--seed", l->landscape.seed, "Seed of the initializations");
  land->add_option("--condition", l->condition, "Condition (local frame), 6 numbers");
  land->add_option("--cluster-radius", l->landscape.cluster_radius_m,
                   "Merge radius of local solutions [m]");
  land->add_option("--out", l->out, "Output directory");
  land->callback([l] { runExperiment("landscape", *l); });

  auto e = std::make_shared<ExperimentOptions>();
  e->request = {200, 7};
  e->out = "out/execution";
  CLI::App* ex = exp->add_subcommand(
      "execution", "Plan and fly sampled conditions: success rate and failure reasons");
  addSessionOptions(ex, &e->files, kPlannerFiles | kPriorFile | kSimFile);
  addRequestOptions(ex, &e->request, &e->jobs);
  ex->add_option("--init", e->init, "Initializer: heuristic, prior or a trajectory file");
  ex->add_option("--out", e->out, "Output directory");
  ex->callback([e] { runExperiment("execution", *e); });

  auto w = std::make_shared<ExperimentOptions>();
  w->request = {3, 1400};
  w->out = "out/waypoints";
  CLI::App* wp =
      exp->add_subcommand("waypoints",
                          "Waypoint count: 3 / 5 / 7 intermediate waypoints on the same boundary "
                          "configurations (faded where J exceeds tau_J)");
  addSessionOptions(wp, &w->files, kPlannerFiles);
  wp->add_option("--seed", w->request.seed, "Seed of the boundary configurations");
  wp->add_option("--conditions", w->request.conditions, "Number of boundary configurations")
      ->check(CLI::Range(1, 100));
  wp->add_option("--counts", w->counts, "Comma-separated odd counts of intermediate waypoints");
  wp->add_option("--out", w->out, "Output directory");
  wp->callback([w] { runExperiment("waypoints", *w); });
}

}  // namespace talon::cli
