#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/experiments/execution.h"
#include "talon/experiments/landscape.h"
#include "talon/experiments/waypoint_count.h"
#include "talon/learn/prior.h"

namespace talon::cli {

namespace {

struct LandscapeOptions {
  planner::PlannerFiles files;
  experiments::LandscapeSettings settings;
  std::string condition = "-1.5,0.0,0.5,1.5,0.0,0.5";
  std::string out = "out/landscape";
};

void runLandscape(const LandscapeOptions& o) {
  if (o.settings.initializations < 1) throw InputError("--inits must be >= 1");
  checkOutputs({o.out + "/landscape.json", o.out + "/landscape.md", o.out + "/landscape.png"},
               true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const scene::Condition c = parseCondition(o.condition, "--condition");
  const auto levels =
      experiments::runLandscape(pipeline, c, o.settings, Progress("landscape: optimizations"));
  const std::string md = experiments::landscapeMarkdown(c, o.settings, levels);
  writeOutput(o.out + "/landscape.json",
              experiments::landscapeJson(pipeline, c, o.settings, levels).dump(1) + "\n");
  writeOutput(o.out + "/landscape.md", md);
  std::cout << md;
  runPlotter("plot_landscape.py", {o.out + "/landscape.json", o.out + "/landscape.png"});
  std::cout << "wrote " << o.out << "/landscape.{json,md,png}\n";
}

struct ExecutionOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string init = "heuristic";
  std::string prior = learn::defaultOnlinePriorPath();
  int conditions = 200;
  std::uint64_t seed = 7;
  int jobs = 0;
  std::string out = "out/execution";
};

void runExecutionStudy(const ExecutionOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  checkOutputs({o.out + "/execution.json", o.out + "/execution.md"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  const std::unique_ptr<planner::Initializer> init = pipeline.initializer(o.init, o.prior);
  const auto runs = experiments::runExecution(pipeline, *init, simulator, o.conditions, o.seed,
                                              threadCount(o.jobs), Progress("execution"));
  const std::string md = experiments::executionMarkdown(runs, o.seed);
  writeOutput(o.out + "/execution.json", experiments::executionJson(runs, o.seed).dump(1) + "\n");
  writeOutput(o.out + "/execution.md", md);
  std::cout << md << "wrote " << o.out << "/execution.{json,md}\n";
}

struct WaypointOptions {
  planner::PlannerFiles files;
  std::uint64_t seed = 1400;
  int conditions = 3;
  std::string counts = "3,5,7";
  std::string out = "out/waypoints";
};

void runWaypoints(const WaypointOptions& o) {
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  std::vector<scene::Condition> conditions;
  for (int k = 0; k < o.conditions; ++k)
    conditions.push_back(pipeline.sampleCondition(o.seed, k));
  if (o.counts.front() == ',' || o.counts.back() == ',' || o.counts.find(",,") != std::string::npos)
    throw InputError("--counts: an empty entry in '" + o.counts + "'");
  std::vector<int> counts;
  for (const std::string& c : splitList(o.counts)) {
    const int n = static_cast<int>(parseInteger(c, "--counts", 1, 31));
    if (std::find(counts.begin(), counts.end(), n) != counts.end())
      throw InputError("--counts: " + c + " is given twice");
    counts.push_back(n);
  }
  if (counts.empty()) throw InputError("--counts: name at least one count of waypoints");
  checkOutputs({o.out + "/waypoints.json", o.out + "/waypoints.md", o.out + "/waypoints.png"},
               true);
  nlohmann::ordered_json j = experiments::runWaypointCount(pipeline, conditions, counts,
                                                           Progress("waypoints: optimizations"));
  j["command"] = invocation();
  const std::string md = experiments::waypointCountMarkdown(j);
  writeOutput(o.out + "/waypoints.json", j.dump(1) + "\n");
  writeOutput(o.out + "/waypoints.md", md);
  std::cout << md;
  runPlotter("plot_waypoints.py", {o.out + "/waypoints.json", o.out + "/waypoints.png"});
  std::cout << "wrote " << o.out << "/waypoints.{json,md,png}\n";
}

}  // namespace

void registerExperimentCommands(CLI::App& app) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's experiments");
  exp->require_subcommand(1);
  auto o = std::make_shared<LandscapeOptions>();
  CLI::App* land = exp->add_subcommand(
      "landscape", "Local solutions under J^(0)..J^(3) from random initializations");
  addPlannerOptions(land, &o->files);
  land->add_option("--inits", o->settings.initializations, "Random initializations per objective");
  land->add_option("--seed", o->settings.seed, "Seed of the initializations");
  land->add_option("--condition", o->condition, "Condition (local frame), 6 numbers");
  land->add_option("--cluster-radius", o->settings.cluster_radius_m,
                   "Merge radius of local solutions [m]");
  land->add_option("--out", o->out, "Output directory");
  land->callback([o] { runLandscape(*o); });

  auto e = std::make_shared<ExecutionOptions>();
  CLI::App* ex = exp->add_subcommand(
      "execution", "Plan and fly sampled conditions: success rate and failure reasons");
  addPlannerOptions(ex, &e->files);
  ex->add_option("--sim", e->sim_file, "Simulator settings (YAML)");
  ex->add_option("--init", e->init, "Initializer: heuristic, prior or a trajectory file");
  ex->add_option("--prior", e->prior, "Prior model for --init prior");
  ex->add_option("--conditions", e->conditions, "Number of conditions");
  ex->add_option("--seed", e->seed, "Condition seed");
  ex->add_option("--jobs", e->jobs, "Threads (default: all cores)");
  ex->add_option("--out", e->out, "Output directory");
  ex->callback([e] { runExecutionStudy(*e); });

  auto w = std::make_shared<WaypointOptions>();
  CLI::App* wp =
      exp->add_subcommand("waypoints",
                          "Waypoint count: 3 / 5 / 7 intermediate waypoints on the same boundary "
                          "configurations (faded where J exceeds tau_J)");
  addPlannerOptions(wp, &w->files);
  wp->add_option("--seed", w->seed, "Seed of the boundary configurations");
  wp->add_option("--conditions", w->conditions, "Number of boundary configurations")
      ->check(CLI::Range(1, 100));
  wp->add_option("--counts", w->counts, "Comma-separated odd counts of intermediate waypoints");
  wp->add_option("--out", w->out, "Output directory");
  wp->callback([w] { runWaypoints(*w); });
}

}  // namespace talon::cli
