#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/statistics.h"
#include "talon/critic/critic.h"
#include "talon/deploy/deployed_planner.h"
#include "talon/experiments/execution.h"
#include "talon/learn/prior.h"
#include "talon/planner/batch.h"

namespace talon::cli {

namespace {

struct BenchPlanOptions {
  planner::PlannerFiles files;
  int conditions = 100;
  std::uint64_t seed = 1;
  std::string init = "heuristic";
  std::string prior = learn::defaultOnlinePriorPath();
  std::string json;
};

void runBenchPlan(const BenchPlanOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  checkOutputs({o.json}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const std::unique_ptr<planner::Initializer> init = pipeline.initializer(o.init, o.prior);
  // One thread: the times are the ones a single planner sees.
  const std::vector<planner::PlanResult> plans =
      planner::planConditions(pipeline, *init, o.seed, o.conditions, 1, {}, Progress("bench plan"));
  nlohmann::ordered_json out = planner::summaryJson(planner::summarize(plans));
  out["seed"] = o.seed;
  out["init"] = init->name();
  out["tau_J"] = pipeline.optimizer().calibration.tau_J;
  std::cout << out.dump(2) << std::endl;
  if (!o.json.empty()) {
    out["runs"] = planner::runsJson(plans);
    writeOutput(o.json, out.dump(1) + "\n");
  }
}

struct BenchSimOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  int rollouts = 40;
  int jobs = 0;
  std::uint64_t seed = 7;
};

void runBenchSim(const BenchSimOptions& o) {
  if (o.rollouts < 1) throw InputError("--rollouts must be >= 1");
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  // Full rollouts, then the same trajectories as label collection flies them (stopped once
  // decided): the speed-up and whether every label agrees.
  const experiments::RolloutThroughput t = experiments::measureRolloutThroughput(
      pipeline, simulator, o.rollouts, o.seed, threadCount(o.jobs));
  const experiments::RolloutThroughput d = experiments::measureRolloutThroughput(
      pipeline, simulator, o.rollouts, o.seed, threadCount(o.jobs), sim::RunOptions{true});
  int agree = 0;
  for (std::size_t i = 0; i < t.outcomes.size(); ++i)
    agree += t.outcomes[i].contact == d.outcomes[i].contact &&
             t.outcomes[i].lift == d.outcomes[i].lift &&
             t.outcomes[i].complete == d.outcomes[i].complete;
  std::cout << nlohmann::ordered_json{{"rollouts", t.rollouts},
                                      {"threads", t.threads},
                                      {"timestep_s", simulator.settings().timestep_s},
                                      {"wall_s", t.wall_s},
                                      {"simulated_s", t.simulated_s},
                                      {"mean_rollout_simulated_s", t.simulated_s / t.rollouts},
                                      {"rollouts_per_s", t.rollouts / t.wall_s},
                                      {"four_second_rollouts_per_s",
                                       t.simulated_s / 4.0 / t.wall_s},
                                      {"real_time_factor", t.simulated_s / t.wall_s},
                                      {"us_per_step_per_thread", t.us_per_step_per_thread},
                                      {"label_collection",
                                       {{"wall_s", d.wall_s},
                                        {"simulated_s", d.simulated_s},
                                        {"stopped_early", d.stopped_early},
                                        {"rollouts_per_s", d.rollouts / d.wall_s},
                                        {"four_second_rollouts_per_s_equivalent",
                                         t.simulated_s / 4.0 / d.wall_s},
                                        {"speedup", t.wall_s / d.wall_s},
                                        {"labels_agree", agree}}}}
                   .dump(2)
            << std::endl;
  if (agree != t.rollouts)
    throw InternalError(fmt::format("{} of {} rollouts changed their labels when stopped early",
                                    t.rollouts - agree, t.rollouts));
}

struct BenchDeployOptions {
  planner::PlannerFiles files;
  std::string online = learn::defaultOnlinePriorPath();
  std::string critic = critic::defaultCriticModelPath();
  std::string critic_file = critic::defaultCriticPath();
  int conditions = 500;
  std::uint64_t seed = 7;
};

// The deployed planner on one thread, one condition after the other: time per plan (prior,
// optimizer calls, critic), calls and acceptance.
void runBenchDeploy(const BenchDeployOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const deploy::DeployedPlanner planner =
      deploy::DeployedPlanner::load(pipeline, o.online, o.critic, o.critic_file);
  opt::Workspace ws = pipeline.makeWorkspace();
  std::vector<double> total, solve, critic_ms, prior;
  int calls = 0, accepted = 0;
  Progress progress("bench deploy: plans");
  for (int k = 0; k < o.conditions; ++k) {
    const deploy::DeployResult r = planner.plan(pipeline.sampleCondition(o.seed, k), ws);
    total.push_back(r.timings.total_ms);
    solve.push_back(r.timings.solve_ms);
    critic_ms.push_back(r.timings.critic_ms);
    prior.push_back(r.timings.prior_ms);
    calls += r.calls();
    accepted += r.ok();
    progress(k + 1, o.conditions);
  }
  auto stats = [](const std::vector<double>& v) {
    return nlohmann::ordered_json{
        {"median", percentile(v, 0.5)}, {"p90", percentile(v, 0.9)}, {"max", percentile(v, 1.0)}};
  };
  std::cout << nlohmann::ordered_json{{"conditions", o.conditions},
                                      {"seed", o.seed},
                                      {"threads", 1},
                                      {"tau_eac", planner.tau()},
                                      {"accepted", static_cast<double>(accepted) / o.conditions},
                                      {"mean_calls", static_cast<double>(calls) / o.conditions},
                                      {"total_ms", stats(total)},
                                      {"solve_ms", stats(solve)},
                                      {"critic_ms", stats(critic_ms)},
                                      {"prior_ms", stats(prior)}}
                   .dump(2)
            << std::endl;
}

}  // namespace

void registerBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks of the planner");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchPlanOptions>();
  CLI::App* plan =
      bench->add_subcommand("plan", "Plan N sampled conditions; timing, pass and usable rates");
  addPlannerOptions(plan, &o->files);
  plan->add_option("--conditions", o->conditions, "Number of conditions");
  plan->add_option("--seed", o->seed, "Condition seed");
  plan->add_option("--init", o->init, "Initializer: heuristic, prior or a trajectory file");
  plan->add_option("--prior", o->prior, "Prior model for --init prior");
  plan->add_option("--json", o->json, "Also write the summary and every run to this file");
  plan->callback([o] { runBenchPlan(*o); });

  auto so = std::make_shared<BenchSimOptions>();
  CLI::App* simb =
      bench->add_subcommand("sim", "Rollout throughput of the simulator on planned trajectories");
  addPlannerOptions(simb, &so->files);
  simb->add_option("--sim", so->sim_file, "Simulator settings (YAML)");
  simb->add_option("--rollouts", so->rollouts, "Number of rollouts");
  simb->add_option("--jobs", so->jobs, "Threads (default: all cores)");
  simb->add_option("--seed", so->seed, "Condition seed");
  simb->callback([so] { runBenchSim(*so); });

  auto dopt = std::make_shared<BenchDeployOptions>();
  CLI::App* dep = bench->add_subcommand(
      "deploy", "The deployed planner on one thread: planning time per stage, calls, acceptance");
  addPlannerOptions(dep, &dopt->files);
  dep->add_option("--online", dopt->online, "Online prior");
  dep->add_option("--critic", dopt->critic, "Critic model");
  dep->add_option("--critic-config", dopt->critic_file, "Critic settings (YAML)");
  dep->add_option("--conditions", dopt->conditions, "Number of conditions");
  dep->add_option("--seed", dopt->seed, "Condition seed");
  dep->callback([dopt] { runBenchDeploy(*dopt); });
}

}  // namespace talon::cli
