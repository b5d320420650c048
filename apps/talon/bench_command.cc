#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/experiments/bench.h"
#include "talon/experiments/execution.h"

namespace talon::cli {

namespace {

struct BenchOptions {
  deploy::SessionFiles files;
  int conditions = 100;
  std::uint64_t seed = 1;
  std::string init = "heuristic";
  std::string json;
  int jobs = 0;
};

void runBenchPlan(const BenchOptions& o) {
  checkOutputs({o.json}, true);
  const deploy::Session session(o.files);
  nlohmann::ordered_json out =
      experiments::benchPlanJson(session, deploy::InitSpec::parse(o.init), o.conditions, o.seed,
                                 !o.json.empty(), Progress("bench plan"));
  if (!o.json.empty()) writeOutput(o.json, out.dump(1) + "\n");
  out.erase("runs");
  std::cout << out.dump(2) << std::endl;
}

}  // namespace

void registerBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks of the planner");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchOptions>();
  CLI::App* plan =
      bench->add_subcommand("plan", "Plan N sampled conditions; timing, pass and usable rates");
  addSessionOptions(plan, &o->files, kPlannerFiles | kPriorFile);
  plan->add_option("--conditions", o->conditions, "Number of conditions");
  plan->add_option("--seed", o->seed, "Condition seed");
  plan->add_option("--init", o->init, "Initializer: heuristic, prior or a trajectory file");
  plan->add_option("--json", o->json, "Also write the summary and every run to this file");
  plan->callback([o] { runBenchPlan(*o); });

  auto s = std::make_shared<BenchOptions>();
  s->conditions = 40;
  s->seed = 7;
  CLI::App* simb =
      bench->add_subcommand("sim", "Rollout throughput of the simulator on planned trajectories");
  addSessionOptions(simb, &s->files, kPlannerFiles | kSimFile);
  simb->add_option("--rollouts", s->conditions, "Number of rollouts")->check(CLI::Range(1, 100000));
  simb->add_option("--jobs", s->jobs, "Threads (default: all cores)");
  simb->add_option("--seed", s->seed, "Condition seed");
  simb->callback([s] {
    const deploy::Session session(s->files);
    std::cout << experiments::rolloutThroughputJson(session, s->conditions, s->seed,
                                                    threadCount(s->jobs))
                     .dump(2)
              << std::endl;
  });

  auto d = std::make_shared<BenchOptions>();
  d->conditions = 500;
  d->seed = 7;
  CLI::App* dep = bench->add_subcommand(
      "deploy", "The deployed planner on one thread: planning time per stage, calls, acceptance");
  addSessionOptions(dep, &d->files, kPlannerFiles | kPriorFile | kCriticFiles | kDeployFile);
  dep->add_option("--conditions", d->conditions, "Number of conditions");
  dep->add_option("--seed", d->seed, "Condition seed");
  dep->callback([d] {
    const deploy::Session session(d->files);
    std::cout << experiments::benchDeployJson(session, d->conditions, d->seed,
                                              Progress("bench deploy: plans"))
                     .dump(2)
              << std::endl;
  });
}

}  // namespace talon::cli
