#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/experiments/rollout_list.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/render.h"
#include "talon/sim/report.h"

namespace talon::cli {

namespace {

struct SimulateOptions {
  deploy::SessionFiles files;
  std::string trajectory, out, log, frames, plot, batch;
  std::uint64_t seed = 0;
  int jobs = 0;
};

void runBatch(const SimulateOptions& o, const deploy::Session& session) {
  if (!o.trajectory.empty()) throw InputError("give a trajectory file or --batch LIST, not both");
  const int threads = threadCount(o.jobs);
  const experiments::RolloutListResult r = experiments::flyRolloutList(
      session, experiments::readRolloutList(o.batch, o.seed), threads, Progress("simulate"));
  std::cout << fmt::format("{} rollouts, {} complete, {} errors ({} threads)\n", r.rollouts,
                           r.complete, r.errors.size(), threads);
  if (!r.errors.empty())
    throw InputError(fmt::format("{} trajectories failed to load, first: {}", r.errors.size(),
                                 r.errors.front()));
}

void runSingle(const SimulateOptions& o, const deploy::Session& session) {
  if (o.trajectory.empty())
    throw InputError("give a trajectory file (talon plan --out) or --batch LIST");
  if (o.out.empty()) throw InputError("--out is required for a single rollout");
  const std::string log_path = !o.log.empty() ? o.log : o.plot.empty() ? "" : o.plot + ".csv";
  checkOutputs({o.out, log_path, o.plot});
  if (!o.frames.empty()) checkWritable(o.frames + "/frame.png", true);
  const planner::TrajectoryFile f = session.read(o.trajectory);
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
  writeFileAtomic(o.out, sim::outcomeJson(out, o.trajectory, o.seed).dump(1) + "\n");
  std::cout << sim::outcomeLine(out) << " -> " << o.out << "\n";
  if (fly.log != nullptr) writeFileAtomic(log_path, sim::logCsv(log));
  if (!o.plot.empty()) {
    runPlotter("plot_rollout.py", {log_path, o.plot});
    std::cout << "plot -> " << o.plot << "\n";
  }
  if (renderer) std::cout << renderer->written() << " frames -> " << o.frames << "\n";
}

void runSimulate(const SimulateOptions& o) {
  const deploy::Session session(o.files);
  if (!o.batch.empty())
    runBatch(o, session);
  else
    runSingle(o, session);
}

struct ExportOptions {
  deploy::SessionFiles files;
  std::string out;
  std::string start = "0,0,2";
};

void runExport(const ExportOptions& o) {
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  session.simulator();  // compiles the model: errors surface here
  writeFileAtomic(o.out, sim::buildMjcf(session.pipeline().robot(), session.pipeline().scene(),
                                        session.simSettings(), parseVec3(o.start, "--start")));
  std::cout << "MJCF -> " << o.out << "\n";
}

}  // namespace

void registerSimulateCommands(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* s = app.add_subcommand("simulate", "Fly a planned trajectory in the MuJoCo simulator");
  addSessionOptions(s, &o->files, kPlannerFiles | kSimFile);
  s->add_option("trajectory", o->trajectory, "Trajectory file written by talon plan");
  s->add_option("--seed", o->seed, "Scene randomization seed");
  s->add_option("--out", o->out, "Outcome JSON");
  s->add_option("--log", o->log, "Per-step log (CSV, at the reference rate)");
  s->add_option("--plot", o->plot, "Plot of tracking error, gripper and object height (PNG)");
  s->add_option("--frames", o->frames, "Directory for rendered frames (approach, touch, lift)");
  s->add_option("--batch", o->batch, "File listing 'trajectory [seed [outcome]]' per line");
  s->add_option("--jobs", o->jobs, "Parallel rollouts for --batch (default: all cores)");
  s->callback([o] { runSimulate(*o); });

  auto e = std::make_shared<ExportOptions>();
  CLI::App* simc = app.add_subcommand("sim", "Simulator utilities");
  simc->require_subcommand(1);
  CLI::App* ex = simc->add_subcommand("export-mjcf", "Write the generated MJCF for inspection");
  addSessionOptions(ex, &e->files, kPlannerFiles | kSimFile);
  ex->add_option("--start", e->start, "Platform position X,Y,Z in the file [m]");
  ex->add_option("--out", e->out, "Output MJCF")->required();
  ex->callback([e] { runExport(*e); });
}

}  // namespace talon::cli
