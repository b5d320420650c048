// One trajectory: `talon plan`, `talon simulate`, `talon sim export-mjcf`, `talon view` and the
// arm's kinematics, `talon robot ik|fk`.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/experiments/rollout_list.h"
#include "talon/robot/delta_arm.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/render.h"
#include "talon/sim/report.h"
#include "talon/view/viewer.h"

namespace talon::cli {

namespace {

struct PlanOptions {
  deploy::SessionFiles files;
  std::string start, end, condition, out, plot, log, frames, batch;
  std::string init = "prior";  // as the Python module: the heuristic needs more than tau_iter
  critic::GraspCostKind grasp_cost = critic::GraspCostKind::kPvo;
  bool deploy = false;
  bool no_optimize = false;  // the initialization as given (e.g. a user's edited z)
  std::uint64_t seed = 0;
  int jobs = 0;
  view::ViewFiles view;
};

scene::Condition chosenCondition(const PlanOptions& o, const deploy::Session& session) {
  const bool world = !o.start.empty() || !o.end.empty();
  if (world && !o.condition.empty())
    throw InputError("give either --start/--end or --condition, not both");
  if (!world && o.condition.empty())
    throw InputError("give --start X,Y,Z --end X,Y,Z or --condition C1,...,C6");
  if (world && (o.start.empty() || o.end.empty()))
    throw InputError("--start and --end go together");
  const scene::Condition c =
      world ? session.pipeline().condition(parseVec3(o.start, "--start"), parseVec3(o.end, "--end"))
            : parseCondition(o.condition, "--condition");
  // Refused before any work, by the option that gave it.
  if (const std::string why = session.pipeline().conditionProblem(c); !why.empty())
    throw InputError((world ? "--start/--end: " : "--condition: ") + why);
  return c;
}

void runPlan(const PlanOptions& o) {
  checkOutputs({o.out, o.plot});
  const deploy::InitSpec init = deploy::InitSpec::parse(o.init);
  const deploy::Session session(o.files);
  const critic::GraspCostKind cost = o.grasp_cost;
  const scene::Condition c = chosenCondition(o, session);
  planner::PlanResult plan;
  std::string not_accepted;
  if (o.deploy && o.no_optimize)
    throw InputError("--no-optimize writes an initialization as given; --deploy optimizes");
  if (o.deploy) {
    if (o.init != "prior")
      throw InputError("--deploy starts from the Online prior; --init " + o.init +
                       " does not apply");
    const deploy::Deployment d = session.deploy(c, cost);
    if (!d.plan.planned())
      throw InputError("no attempt could be planned: " + d.result.attempts.back().rejection);
    session.save(o.out, d.plan, cost, {{"deployment", deploy::deploymentJson(d.result)}});
    std::cout << deploy::deploymentSummary(d.result, d.plan) << " -> " << o.out << "\n";
    if (!d.result.ok())
      not_accepted = fmt::format(
          "no trajectory reached tau_EAC in {} calls; the last is written for inspection to {}",
          d.result.calls(), o.out);
    plan = d.plan;
  } else {
    planner::PlanOptions options;
    options.optimize = !o.no_optimize;
    plan = session.plan(c, init, cost, nullptr, options);
    if (!plan.planned()) throw InputError("initialization failed: " + plan.init.message);
    planner::refuseUnoptimizable(plan);
    session.save(o.out, plan, cost);
    std::cout << planner::planSummary(plan, session.pipeline().optimizer().calibration) << " -> "
              << o.out << "\n";
  }
  if (!o.plot.empty()) {
    view::plot("plot_trajectory.py", {o.out, o.plot});
    std::cout << "picture -> " << o.plot << "\n";
  }
  if (!not_accepted.empty()) throw NotPassed(not_accepted);
  if (!plan.usable())
    throw NotPassed(fmt::format("the plan is not usable ({}); written for inspection to {}",
                                plan.report.failure, o.out));
}

// A temporary file that is removed when it goes out of scope.
struct ScratchFile {
  explicit ScratchFile(std::string p) : path(std::move(p)) {}
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
  const std::string path;
};

void runSimulate(const PlanOptions& o) {
  const deploy::Session session(o.files);
  const std::string& trajectory = o.view.trajectory;
  if (!o.batch.empty()) {
    if (!trajectory.empty()) throw InputError("give a trajectory file or --batch LIST, not both");
    const int threads = threadCount(o.jobs);
    const experiments::RolloutListResult r = experiments::flyRolloutList(
        session, experiments::readRolloutList(o.batch, o.seed, session.files().named()), threads,
        Progress("simulate"));
    std::cout << fmt::format("{} rollouts, {} complete, {} errors ({} threads)\n", r.rollouts,
                             r.complete, r.errors.size(), threads);
    if (!r.errors.empty())
      throw InputError(fmt::format("{} trajectories failed to load, first: {}", r.errors.size(),
                                   r.errors.front()));
    return;
  }
  if (trajectory.empty())
    throw InputError("give a trajectory file (talon plan --out) or --batch LIST");
  if (o.out.empty()) throw InputError("--out is required for a single rollout");
  checkOutputs({o.out, o.log, o.plot});
  if (!o.frames.empty()) checkWritable(o.frames + "/frame.png", true);
  const planner::TrajectoryFile f = session.read(trajectory);
  std::vector<sim::LogRow> log;
  deploy::FlyOptions fly;
  if (!o.log.empty() || !o.plot.empty()) fly.log = &log;
  std::unique_ptr<sim::FrameRenderer> renderer;
  if (!o.frames.empty()) {
    renderer = std::make_unique<sim::FrameRenderer>(session.simulator(), o.frames,
                                                    f.reference.grasp_time_s);
    fly.observer = [&](const mjModel_* m, const mjData_* d, double t) {
      renderer->observe(m, d, t);
    };
  }
  const sim::Outcome out = session.fly(f.condition, f.z, o.seed, fly);
  // All outputs or none (a full disk on the log leaves no outcome either).
  StagedOutputs files;
  files.write(o.out, sim::outcomeJson(out, trajectory, o.seed,
                                      planner::trajectoryChecksum(f.condition, f.z))
                             .dump(1) +
                         "\n");
  if (!o.log.empty()) {
    const std::string staged_log = files.write(o.log, sim::logCsv(log));
    // The plot script reads the staged log and writes the staged figure.
    if (!o.plot.empty()) view::plot("plot_rollout.py", {staged_log, files.temporary(o.plot)});
  } else if (!o.plot.empty()) {
    // The plot alone: its log goes to a temporary beside the figure, never kept (a file named
    // after the plot, "P.csv", would be an output nobody asked for).
    const ScratchFile scratch(temporaryFileFor(o.plot));
    writeFileAtomic(scratch.path, sim::logCsv(log));
    view::plot("plot_rollout.py", {scratch.path, files.temporary(o.plot)});
  }
  files.commit();
  std::cout << sim::outcomeLine(out) << " -> " << o.out << "\n";
  if (!o.plot.empty()) std::cout << "plot -> " << o.plot << "\n";
  if (renderer) std::cout << renderer->written() << " frames -> " << o.frames << "\n";
}

void registerPlan(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* plan = app.add_subcommand("plan", "Plan a whole-body grasping trajectory");
  addSessionOptions(plan, &o->files);
  plan->add_option("--start", o->start, "Start platform position X,Y,Z, world frame [m]");
  plan->add_option("--end", o->end, "End platform position X,Y,Z, world frame [m]");
  plan->add_option("--condition", o->condition,
                   "Condition c = start and end in the grasp-centred local frame, 6 numbers [m]");
  plan->add_option(
      "--init", o->init,
      "Initialization: 'prior' (the Online prior), 'heuristic' or a trajectory JSON file with z");
  plan->add_option("--out", o->out, "Output trajectory JSON")->required();
  plan->add_option("--plot", o->plot, "Also draw the trajectory (PNG)");
  plan->add_flag("--no-optimize", o->no_optimize,
                 "Write the initialization as it is, with its objective and inspection, marked "
                 "not_optimized (e.g. --init FILE of an edited trajectory, to fly it)");
  plan->add_flag("--deploy", o->deploy,
                 "The deployed planner: Online prior -> optimizer -> critic accept, or retry "
                 "from the fixed perturbations (<= 4 calls)");
  addChoice(plan, "--grasp-cost", &o->grasp_cost,
            "Grasping cost: 'pvo', the prescribed position, velocity and orientation terms, or "
            "'eac', the frozen critic's energy as the grasping cost (the paper's learned "
            "grasping cost)");
  plan->callback([o] { runPlan(*o); });

  auto s = std::make_shared<PlanOptions>();
  CLI::App* sim =
      app.add_subcommand("simulate", "Fly a planned trajectory in the MuJoCo simulator");
  addSessionOptions(sim, &s->files, kPlannerFiles | kSimFile);
  sim->add_option("trajectory", s->view.trajectory, "Trajectory file written by talon plan");
  sim->add_option("--seed", s->seed, "Scene randomization seed");
  sim->add_option("--out", s->out, "Outcome JSON");
  sim->add_option("--log", s->log, "Per-step log (CSV, at the reference rate)");
  sim->add_option("--plot", s->plot, "Plot of tracking error, gripper and object height (PNG)");
  sim->add_option("--frames", s->frames,
                  "Directory for rendered frames around the grasp (frame_*.ppm, replaced; it may "
                  "hold none of the call's inputs)");
  sim->add_option("--batch", s->batch, "File listing 'trajectory [seed [outcome]]' per line");
  sim->add_option("--jobs", s->jobs, "Parallel rollouts for --batch (default: all cores)");
  sim->callback([s] { runSimulate(*s); });

  auto e = std::make_shared<PlanOptions>();
  e->start = "0,0,2";
  CLI::App* tools = app.add_subcommand("sim", "Simulator utilities");
  tools->require_subcommand(1);
  CLI::App* ex = tools->add_subcommand("export-mjcf", "Write the generated MJCF for inspection");
  addSessionOptions(ex, &e->files, kPlannerFiles | kSimFile);
  ex->add_option("--start", e->start, "Platform position X,Y,Z in the file [m]");
  ex->add_option("--out", e->out, "Output MJCF")->required();
  ex->callback([e] {
    checkOutputs({e->out});
    const deploy::Session session(e->files);
    session.simulator();  // compiles the model: errors surface here
    const Vec3 start = parseVec3(e->start, "--start");
    const std::string bad =
        sim::restingStartProblem(session.pipeline().robot(), session.pipeline().scene(), start);
    if (!bad.empty()) throw InputError("--start: " + bad);
    writeFileAtomic(e->out, sim::buildMjcf(session.pipeline().robot(), session.pipeline().scene(),
                                           session.simSettings(), start));
    std::cout << "MJCF -> " << e->out << "\n";
  });

  auto v = std::make_shared<PlanOptions>();
  CLI::App* page = app.add_subcommand(
      "view", "Write a self-contained HTML page that shows a trajectory (and a rollout) in 3-D");
  addSessionOptions(page, &v->files, kPlannerFiles | kSimFile);
  page->add_option("trajectory", v->view.trajectory, "Trajectory file written by talon plan")
      ->required();
  page->add_option("--rollout", v->view.rollout, "Rollout log (talon simulate --log) to show");
  page->add_option("--outcome", v->view.outcome, "Its outcome (talon simulate --out), the legend");
  page->add_option("--title", v->view.title, "Page title (default: the trajectory file)");
  page->add_option("--out", v->out, "Output HTML page")->required();
  page->callback([v] {
    checkOutputs({v->out});
    const deploy::Session session(v->files);
    std::string summary;
    const std::string html =
        view::pageOf(session.pipeline(), session.simSettings(), v->view, &summary);
    writeFileAtomic(v->out, html);
    std::cout << fmt::format("viewer ({}, {:.0f} kB) -> {}\n", summary, html.size() / 1024.0,
                             v->out);
  });
}

void registerRobot(CLI::App& app) {
  auto file = std::make_shared<std::string>(robot::defaultRobotPath());
  auto point = std::make_shared<std::string>(), joints = std::make_shared<std::string>();
  CLI::App* robot = app.add_subcommand("robot", "Kinematics of the aerial manipulator");
  const auto print = [](const char* key, bool reachable, const Vec3& v, bool feasible) {
    nlohmann::ordered_json out = {
        {key, reachable ? nlohmann::ordered_json::array({v.x(), v.y(), v.z()}) : nullptr},
        {"feasible", feasible}};
    return out;
  };
  robot->require_subcommand(1);
  CLI::App* ik = robot->add_subcommand(
      "ik", "Delta-arm inverse kinematics: end-effector point in F_D [m] -> joint angles [rad]");
  ik->add_option("--point", *point, "End-effector point X,Y,Z in F_D [m] (z < 0 below)")
      ->required();
  ik->add_option("--robot", *file, "Robot file (YAML)");
  ik->callback([file, point, print] {
    const robot::DeltaArm arm(robot::loadRobotParams(*file).delta);
    const Vec3 p_D = parseVec3(*point, "--point");
    const robot::DeltaIkResult r = arm.inverse(p_D);
    nlohmann::ordered_json out = print("joints", r.reachable, r.joints_rad, r.feasible());
    if (!r.feasible()) out["reason"] = arm.ikProblem(p_D, r);
    std::cout << out.dump() << std::endl;
  });
  CLI::App* fk = robot->add_subcommand(
      "fk", "Delta-arm forward kinematics: joint angles [rad] -> end-effector point in F_D [m]");
  fk->add_option("--joints", *joints, "Joint angles A,B,C [rad] (0 = horizontal, + = down)")
      ->required();
  fk->add_option("--robot", *file, "Robot file (YAML)");
  fk->callback([file, joints, print] {
    const robot::DeltaArm arm(robot::loadRobotParams(*file).delta);
    const robot::DeltaFkResult r = arm.forward(parseVec3(*joints, "--joints"));
    nlohmann::ordered_json out = print("point", r.reachable, r.p_D_m, r.feasible());
    if (!r.feasible()) out["reason"] = robot::DeltaArm::fkProblem(r);
    std::cout << out.dump() << std::endl;
  });
}

}  // namespace

void registerPlanCommands(CLI::App& app) {
  registerPlan(app);
  registerRobot(app);
}

}  // namespace talon::cli
