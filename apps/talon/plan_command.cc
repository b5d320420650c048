#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"

namespace talon::cli {

namespace {

struct PlanOptions {
  deploy::SessionFiles files;
  std::string start, end, condition;
  std::string init = "heuristic";
  std::string out, plot;
  bool deploy = false;
  std::string grasp_cost = "pvo";
};

scene::Condition chosenCondition(const PlanOptions& o, const deploy::Session& session) {
  const bool world = !o.start.empty() || !o.end.empty();
  if (world && !o.condition.empty())
    throw InputError("give either --start/--end or --condition, not both");
  if (!world && o.condition.empty())
    throw InputError("give --start X,Y,Z --end X,Y,Z or --condition C1,...,C6");
  if (world && (o.start.empty() || o.end.empty()))
    throw InputError("--start and --end go together");
  if (world)
    return session.pipeline().condition(parseVec3(o.start, "--start"), parseVec3(o.end, "--end"));
  return parseCondition(o.condition, "--condition");
}

void printPlan(const deploy::Session& session, const planner::PlanResult& plan,
               critic::GraspCostKind cost, const std::string& out) {
  const opt::OptimizationResult& r = plan.optimization;
  const opt::Calibration& cal = session.pipeline().optimizer().calibration;
  std::cout << fmt::format(
      "status {}  J {:.2f} ({}tau_J {:.4g}, {})  usable {}{}\n"
      "grasp errors: position {:.2f} mm, velocity {:.3f} m/s, thrust direction {:.2f} deg at t_g "
      "{:.3f} s\n"
      "{} iterations, {} evaluations; init {:.2f} ms, solve {:.2f} ms, inspect {:.2f} ms; "
      "duration {:.2f} s -> {}\n",
      opt::statusName(r.status), r.objective,
      cal.penaltiesOnly() ? fmt::format("penalty part {:.2f} vs ", r.penalty_objective) : "",
      cal.tau_J, r.passed ? "passed" : "not passed", plan.usable() ? "yes" : "no",
      plan.usable() ? "" : " (" + plan.report.failure + ")", 1e3 * r.grasp.position_m,
      r.grasp.velocity_m_s, r.grasp.thrust_direction_deg, r.grasp_time_s, r.iterations,
      r.evaluations, plan.timings.init_ms, plan.timings.solve_ms, plan.timings.inspect_ms,
      plan.report.duration_s, out);
  if (cost == critic::GraspCostKind::kEac)
    std::cout << fmt::format(
        "grasp cost eac: lambda_EAC E_EAC {:.3f}, support {:.3f} (the pass test bounds the generic "
        "penalties)\n",
        r.terms[static_cast<int>(opt::Term::kGraspLearned)],
        r.terms[static_cast<int>(opt::Term::kSupport)]);
}

void printDeployment(const deploy::Deployment& d, const std::string& out) {
  const deploy::DeployResult& r = d.result;
  for (const deploy::Attempt& a : r.attempts)
    std::cout << fmt::format(
        "call {} ({}): {}\n", a.call, a.plan.init.method,
        a.accepted ? fmt::format("accepted, J {:.1f}, score {:.3f} >= tau_EAC {:.3f}, p_complete "
                                 "{:.2f}",
                                 a.plan.optimization.objective, a.critic.score, r.tau,
                                 a.critic.probability(critic::Head::kComplete))
                   : "rejected: " + a.rejection);
  std::cout << fmt::format(
      "{} after {} call(s); prior {:.3f} ms, optimizer {:.2f} ms, critic {:.3f} ms, total {:.2f} "
      "ms; usable {} -> {}\n",
      r.ok() ? "accepted" : "NOT accepted", r.calls(), r.timings.prior_ms, r.timings.solve_ms,
      r.timings.critic_ms, r.timings.total_ms, d.plan.usable() ? "yes" : "no", out);
}

void runPlan(const PlanOptions& o) {
  checkOutputs({o.out, o.plot});
  for (const std::string& in : o.files.all())
    refuseOverwritingInputs(o.out, {in});
  const deploy::Session session(o.files);
  const critic::GraspCostKind cost = parseEnum<critic::GraspCostKind>(o.grasp_cost, "--grasp-cost");
  const scene::Condition c = chosenCondition(o, session);
  planner::PlanResult plan;
  std::string not_accepted;
  if (o.deploy) {
    if (o.init != "heuristic" && o.init != "prior")
      throw InputError("--deploy starts from the Online prior; --init does not apply");
    const deploy::Deployment d = session.deploy(c, cost);
    if (!d.plan.planned())
      throw InputError("no attempt could be planned: " + d.result.attempts.back().rejection);
    session.save(o.out, d.plan, cost, {{"deployment", deploy::deploymentJson(d.result)}});
    printDeployment(d, o.out);
    if (!d.result.ok())
      not_accepted = fmt::format(
          "no trajectory reached tau_EAC in {} calls; the last is written for inspection to {}",
          d.result.calls(), o.out);
    plan = d.plan;
  } else {
    const deploy::InitSpec init = deploy::InitSpec::parse(o.init);
    if (init.kind == deploy::InitSpec::Kind::kFile) refuseOverwritingInputs(o.out, {init.path});
    plan = session.plan(c, init, cost);
    if (!plan.planned()) throw InputError("initialization failed: " + plan.init.message);
    planner::refuseUnoptimizable(plan);
    session.save(o.out, plan, cost);
    printPlan(session, plan, cost, o.out);
  }
  if (!o.plot.empty()) {
    runPlotter("plot_trajectory.py", {o.out, o.plot});
    std::cout << "picture -> " << o.plot << "\n";
  }
  if (!not_accepted.empty()) throw NotPassed(not_accepted);
  if (!plan.usable())
    throw NotPassed(fmt::format("the plan is not usable ({}); written for inspection to {}",
                                plan.report.failure, o.out));
}

}  // namespace

void registerPlanCommands(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* plan = app.add_subcommand("plan", "Plan a whole-body grasping trajectory");
  addSessionOptions(plan, &o->files);
  plan->add_option("--start", o->start, "Start platform position X,Y,Z, world frame [m]");
  plan->add_option("--end", o->end, "End platform position X,Y,Z, world frame [m]");
  plan->add_option("--condition", o->condition,
                   "Condition c = start and end in the grasp-centred local frame, 6 numbers [m]");
  plan->add_option("--init", o->init,
                   "Initialization: 'heuristic', 'prior' or a trajectory JSON file with z");
  plan->add_option("--out", o->out, "Output trajectory JSON")->required();
  plan->add_option("--plot", o->plot, "Also draw the trajectory (PNG)");
  plan->add_flag("--deploy", o->deploy,
                 "The deployed planner: Online prior -> optimizer -> critic accept, or retry "
                 "from the fixed perturbations (<= 4 calls)");
  plan->add_option("--grasp-cost", o->grasp_cost,
                   "Grasping cost: 'pvo' (the prescribed position, velocity, orientation terms) "
                   "or 'eac' (the frozen critic's energy, eq:eac_grasping_cost)")
      ->check(CLI::IsMember({"pvo", "eac"}));
  plan->callback([o] { runPlan(*o); });
}

}  // namespace talon::cli
