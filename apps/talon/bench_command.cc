#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"
#include "talon/sim/simulator.h"

namespace talon::cli {

namespace {

struct BenchPlanOptions {
  PlannerFiles files;
  int conditions = 100;
  std::uint64_t seed = 1;
  std::string init = "heuristic";
  std::string json;
};

void runBenchPlan(const BenchPlanOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  if (o.init != "heuristic")
    throw InputError("--init: only 'heuristic' is available (got '" + o.init + "')");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  opt::WholeBodyProblem problem(setup.robot, setup.scene, setup.optimizer);
  const init::HeuristicInitializer heuristic(setup.robot, setup.scene, setup.heuristic,
                                             setup.optimizer.pieces,
                                             setup.optimizer.grasp_waypoint);
  std::vector<double> solve_ms, init_ms, iterations, pos_err, vel_err, dir_err, objective;
  int passed = 0, usable = 0, usable_and_passed = 0, agree = 0, init_failed = 0;
  int passed_but_unusable_resampled = 0;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (int k = 0; k < o.conditions; ++k) {
    const scene::Condition c = scene::sampleCondition(setup.scene.conditions, o.seed, k);
    problem.setCondition(c);
    const init::HeuristicResult h = heuristic.initialize(problem.start(), problem.end());
    init_ms.push_back(h.init_ms);
    if (!h.ok) {
      ++init_failed;
      continue;
    }
    const opt::OptimizationResult r = opt::optimize(problem, h.z);
    const opt::TrajectoryReport rep = opt::inspect(problem, r.z, 1e-3);
    solve_ms.push_back(r.solve_ms);
    iterations.push_back(r.iterations);
    pos_err.push_back(r.grasp.position_m);
    vel_err.push_back(r.grasp.velocity_m_s);
    dir_err.push_back(r.grasp.thrust_direction_deg);
    objective.push_back(r.objective);
    passed += r.passed;
    usable += rep.usable;
    usable_and_passed += (r.passed && rep.usable);
    agree += (r.passed == rep.usable);
    passed_but_unusable_resampled += (r.passed && !rep.usable);
    runs.push_back({{"index", k},
                    {"objective", r.objective},
                    {"iterations", r.iterations},
                    {"solve_ms", r.solve_ms},
                    {"init_ms", h.init_ms},
                    {"passed", r.passed},
                    {"usable", rep.usable},
                    {"status", opt::statusName(r.status)},
                    {"failure", rep.failure}});
    if ((k + 1) % std::max(1, o.conditions / 20) == 0 || k + 1 == o.conditions)
      std::cerr << fmt::format("\rbench plan: {}/{} conditions", k + 1, o.conditions) << std::flush;
  }
  std::cerr << "\n";
  const int n = o.conditions;
  nlohmann::ordered_json out;
  out["conditions"] = n;
  out["seed"] = o.seed;
  out["init"] = o.init;
  out["init_failures"] = init_failed;
  out["solve_ms"] = {{"median", percentile(solve_ms, 0.5)}, {"p90", percentile(solve_ms, 0.9)}};
  out["init_ms"] = {{"median", percentile(init_ms, 0.5)}, {"p90", percentile(init_ms, 0.9)}};
  out["iterations_median"] = percentile(iterations, 0.5);
  out["objective_median"] = percentile(objective, 0.5);
  out["pass_rate"] = static_cast<double>(passed) / n;
  out["usable_rate"] = static_cast<double>(usable) / n;
  out["pass_usable_agreement"] =
      static_cast<double>(agree) / std::max<std::size_t>(1, solve_ms.size());
  out["passed_but_not_usable_on_1ms_resampling"] = passed_but_unusable_resampled;
  out["tau_J"] = setup.optimizer.tau_J;
  auto pct = [&](const std::vector<double>& v) {
    return nlohmann::ordered_json{
        {"p50", percentile(v, 0.5)}, {"p90", percentile(v, 0.9)}, {"p99", percentile(v, 0.99)}};
  };
  out["grasp_errors"] = {{"position_m", pct(pos_err)},
                         {"velocity_m_s", pct(vel_err)},
                         {"thrust_direction_deg", pct(dir_err)}};
  std::cout << out.dump(2) << std::endl;
  if (!o.json.empty()) {
    out["runs"] = runs;
    std::ofstream f(o.json);
    if (!f) throw InputError("--json: cannot write " + o.json);
    f << out.dump(1) << "\n";
  }
}

struct BenchSimOptions {
  PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  int rollouts = 40;
  int jobs = 0;
  std::uint64_t seed = 7;
};

void runBenchSim(const BenchSimOptions& o) {
  if (o.rollouts < 1) throw InputError("--rollouts must be >= 1");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const sim::SimSettings settings = sim::loadSimSettings(o.sim_file);
  const sim::Simulator simulator(setup.robot, setup.scene, settings);
  // Plan the trajectories first (not timed).
  opt::WholeBodyProblem problem(setup.robot, setup.scene, setup.optimizer);
  const init::HeuristicInitializer heuristic(setup.robot, setup.scene, setup.heuristic,
                                             setup.optimizer.pieces,
                                             setup.optimizer.grasp_waypoint);
  std::vector<sim::Reference> refs;
  for (int k = 0; k < o.rollouts; ++k) {
    problem.setCondition(scene::sampleCondition(setup.scene.conditions, o.seed, k));
    const init::HeuristicResult h = heuristic.initialize(problem.start(), problem.end());
    if (!h.ok) continue;
    const opt::OptimizationResult r = opt::optimize(problem, h.z);
    traj::MincoS3 minco;
    problem.buildTrajectory(r.z, &minco);
    refs.push_back(sim::Reference::fromMinco(minco, r.grasp_time_s, settings.reference_rate_hz));
  }
  const int threads = threadCount(o.jobs);
  std::vector<double> simulated(refs.size(), 0.0);
  const auto start = std::chrono::steady_clock::now();
  parallelFor(
      static_cast<int>(refs.size()), threads, [] { return 0; },
      [&](int, int i) { simulated[i] = simulator.run(refs[i], i).simulated_s; });
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double sim_total = 0.0;
  for (double s : simulated)
    sim_total += s;
  const double steps = sim_total / settings.timestep_s;
  nlohmann::ordered_json out{{"rollouts", refs.size()},
                             {"threads", threads},
                             {"timestep_s", settings.timestep_s},
                             {"wall_s", wall},
                             {"simulated_s", sim_total},
                             {"mean_rollout_simulated_s", sim_total / refs.size()},
                             {"rollouts_per_s", refs.size() / wall},
                             {"four_second_rollouts_per_s", sim_total / 4.0 / wall},
                             {"real_time_factor", sim_total / wall},
                             {"us_per_step_per_thread", 1e6 * wall * threads / steps}};
  std::cout << out.dump(2) << std::endl;
}

}  // namespace

void registerBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks of the planner");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchPlanOptions>();
  CLI::App* plan =
      bench->add_subcommand("plan", "Plan N sampled conditions; timing, pass and usable rates");
  o->files.addOptions(plan);
  plan->add_option("--conditions", o->conditions, "Number of conditions")->capture_default_str();
  plan->add_option("--seed", o->seed, "Condition seed")->capture_default_str();
  plan->add_option("--init", o->init, "Initializer (heuristic)")->capture_default_str();
  plan->add_option("--json", o->json, "Also write the summary and every run to this file");
  plan->callback([o] { runBenchPlan(*o); });

  auto so = std::make_shared<BenchSimOptions>();
  CLI::App* simb =
      bench->add_subcommand("sim", "Rollout throughput of the simulator on planned trajectories");
  so->files.addOptions(simb);
  simb->add_option("--sim", so->sim_file, "Simulator settings (YAML)")->capture_default_str();
  simb->add_option("--rollouts", so->rollouts, "Number of rollouts")->capture_default_str();
  simb->add_option("--jobs", so->jobs, "Threads (default: all cores)");
  simb->add_option("--seed", so->seed, "Condition seed")->capture_default_str();
  simb->callback([so] { runBenchSim(*so); });
}

}  // namespace talon::cli
