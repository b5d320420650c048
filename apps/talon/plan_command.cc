#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/learn/prior.h"
#include "trajectory_json.h"

namespace talon::cli {

namespace {

struct PlanOptions {
  PlannerFiles files;
  std::string start, end, condition;
  std::string init = "heuristic";
  std::string prior = std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors";
  std::string out;
  std::string plot;
};

void runPlan(const PlanOptions& o) {
  const bool world = !o.start.empty() || !o.end.empty();
  if (world && !o.condition.empty())
    throw InputError("give either --start/--end or --condition, not both");
  if (!world && o.condition.empty())
    throw InputError("give --start X,Y,Z --end X,Y,Z or --condition C1,...,C6");
  if (world && (o.start.empty() || o.end.empty()))
    throw InputError("--start and --end go together");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  opt::WholeBodyProblem problem(setup.robot, setup.scene, setup.optimizer);
  if (world) {
    problem.setEndpoints(parseVec3(o.start, "--start"), parseVec3(o.end, "--end"));
  } else {
    const std::vector<double> c = parseNumbers(o.condition, 6, "--condition");
    problem.setCondition(scene::Condition::fromVector(Eigen::Map<const Vec6>(c.data())));
  }

  init::HeuristicResult heuristic;
  VecX z0;
  double init_ms = 0.0;
  if (o.init == "heuristic") {
    const init::HeuristicInitializer h(setup.robot, setup.scene, setup.heuristic,
                                       setup.optimizer.pieces, setup.optimizer.grasp_waypoint);
    heuristic = h.initialize(problem.start(), problem.end());
    init_ms = heuristic.init_ms;
    if (!heuristic.ok) {
      nlohmann::ordered_json j{{"status", "init_failed"},
                               {"reason", heuristic.message},
                               {"start_W", toJson(problem.start())},
                               {"end_W", toJson(problem.end())}};
      writeFileAtomic(o.out, j.dump(1) + "\n");
      throw InputError("initialization failed: " + heuristic.message);
    }
    z0 = heuristic.z;
  } else if (o.init == "prior") {
    const auto t0 = std::chrono::steady_clock::now();
    const learn::TrajectoryPrior prior = learn::TrajectoryPrior::load(o.prior);
    const scene::Condition c{setup.scene.worldToLocal(problem.start()),
                             setup.scene.worldToLocal(problem.end())};
    z0 = prior.predict(c.vector());
    init_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  } else {
    z0 = readZ(o.init, problem.numVariables());
  }
  const opt::OptimizationResult r = opt::optimize(problem, z0);
  const opt::TrajectoryReport report = opt::inspect(problem, r.z, 1e-3);
  const nlohmann::ordered_json j =
      trajectoryJson(problem, r, report, init_ms, o.init == "heuristic" ? &heuristic : nullptr);
  writeFileAtomic(o.out, j.dump(1) + "\n");

  std::cout << fmt::format(
      "status {}  J {:.2f} (tau_J {:.4g}, {})  usable {}{}\n"
      "grasp errors: position {:.2f} mm, velocity {:.3f} m/s, thrust direction {:.2f} deg at t_g "
      "{:.3f} s\n"
      "{} iterations, {} evaluations, solve {:.2f} ms, init {:.2f} ms, duration {:.2f} s -> {}\n",
      opt::statusName(r.status), r.objective, setup.optimizer.tau_J,
      r.passed ? "passed" : "not passed", report.usable ? "yes" : "no",
      report.usable ? "" : " (" + report.failure + ")", 1e3 * r.grasp.position_m,
      r.grasp.velocity_m_s, r.grasp.thrust_direction_deg, r.grasp_time_s, r.iterations,
      r.evaluations, r.solve_ms, init_ms, report.duration_s, o.out);
  if (!o.plot.empty()) {
    const std::string command =
        fmt::format("/usr/bin/python3 '{}/tools/plot_trajectory.py' '{}' '{}'", TALON_SOURCE_DIR,
                    o.out, o.plot);
    if (std::system(command.c_str()) != 0)
      throw InputError(
          "--plot: the plotter failed (needs /usr/bin/python3 with matplotlib: "
          "scripts/install-deps.sh)");
    std::cout << "picture -> " << o.plot << "\n";
  }
}

}  // namespace

void registerPlanCommands(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* plan = app.add_subcommand("plan", "Plan a whole-body grasping trajectory");
  o->files.addOptions(plan);
  plan->add_option("--start", o->start, "Start platform position X,Y,Z, world frame [m]");
  plan->add_option("--end", o->end, "End platform position X,Y,Z, world frame [m]");
  plan->add_option("--condition", o->condition,
                   "Condition c = start and end in the grasp-centred local frame, 6 numbers [m]");
  plan->add_option("--init", o->init,
                   "Initialization: 'heuristic', 'prior' or a trajectory JSON file with z")
      ->capture_default_str();
  plan->add_option("--prior", o->prior, "Prior model for --init prior (safetensors)")
      ->capture_default_str();
  plan->add_option("--out", o->out, "Output trajectory JSON")->required();
  plan->add_option("--plot", o->plot, "Also draw the trajectory (PNG)");
  plan->callback([o] { runPlan(*o); });
}

}  // namespace talon::cli
