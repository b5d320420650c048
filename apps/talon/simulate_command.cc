#include <fmt/format.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/experiments/rollout_list.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/render.h"
#include "talon/sim/report.h"
#include "talon/sim/simulator.h"

namespace talon::cli {

namespace {

struct SimulateOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string trajectory;
  std::uint64_t seed = 0;
  std::string out;
  std::string log;
  std::string frames;
  std::string plot;
  std::string batch;
  int jobs = 0;
};

void runBatch(const SimulateOptions& o, const planner::Pipeline& pipeline,
              const sim::Simulator& simulator) {
  if (!o.trajectory.empty()) throw InputError("give a trajectory file or --batch LIST, not both");
  const int threads = threadCount(o.jobs);
  const experiments::RolloutListResult r = experiments::flyRolloutList(
      pipeline, simulator, experiments::readRolloutList(o.batch, o.seed), threads,
      Progress("simulate"));
  std::cout << fmt::format("{} rollouts, {} complete, {} errors ({} threads)\n", r.rollouts,
                           r.complete, r.errors.size(), threads);
  if (!r.errors.empty())
    throw InputError(fmt::format("{} trajectories failed to load, first: {}", r.errors.size(),
                                 r.errors.front()));
}

void runSingle(const SimulateOptions& o, const planner::Pipeline& pipeline,
               const sim::Simulator& simulator) {
  if (o.trajectory.empty())
    throw InputError("give a trajectory file (talon plan --out) or --batch LIST");
  if (o.out.empty()) throw InputError("--out is required for a single rollout");
  const std::string log_path = !o.log.empty() ? o.log : o.plot.empty() ? "" : o.plot + ".csv";
  checkOutputs({o.out, log_path, o.plot});
  if (!o.frames.empty()) checkWritable(o.frames + "/frame.png", true);
  const planner::TrajectoryFile f = planner::readTrajectoryFile(o.trajectory, pipeline);
  std::vector<sim::LogRow> log;
  const bool want_log = !o.log.empty() || !o.plot.empty();
  std::unique_ptr<sim::FrameRenderer> renderer;
  sim::StepObserver observer;
  if (!o.frames.empty()) {
    renderer = std::make_unique<sim::FrameRenderer>(simulator, o.frames, f.reference.grasp_time_s);
    observer = [&](const mjModel_* m, const void* d, double t) { renderer->observe(m, d, t); };
  }
  const sim::Outcome out = simulator.run(f.reference, o.seed, want_log ? &log : nullptr, observer);
  writeFileAtomic(o.out, sim::outcomeJson(out, o.trajectory, o.seed).dump(1) + "\n");
  std::cout << fmt::format(
      "contact {} lift {} complete {}  failure {}{}  (mass {:.3f} kg, friction {:.2f}, touch "
      "offset {:.1f} mm, tracking rms {:.1f} mm) -> {}\n",
      out.contact, out.lift, out.complete, sim::failureName(out.failure),
      out.detail.empty() ? "" : " (" + out.detail + ")", out.scene.object_mass_kg,
      out.scene.friction, 1e3 * out.ee_offset_at_touch_m, 1e3 * out.tracking_rms_m, o.out);
  if (want_log) writeFileAtomic(log_path, sim::logCsv(log));
  if (!o.plot.empty()) {
    runPlotter("plot_rollout.py", {log_path, o.plot});
    std::cout << "plot -> " << o.plot << "\n";
  }
  if (renderer) std::cout << renderer->written() << " frames -> " << o.frames << "\n";
}

void runSimulate(const SimulateOptions& o) {
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  if (!o.batch.empty())
    runBatch(o, pipeline, simulator);
  else
    runSingle(o, pipeline, simulator);
}

struct ExportOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string out;
  std::string start = "0,0,2";
};

void runExport(const ExportOptions& o) {
  checkOutputs({o.out});
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::SimSettings settings = sim::loadSimSettings(o.sim_file);
  const std::string xml =
      sim::buildMjcf(pipeline.robot(), pipeline.scene(), settings, parseVec3(o.start, "--start"));
  const sim::Simulator check(pipeline.robot(), pipeline.scene(),
                             settings);  // compiles it: errors surface here
  writeFileAtomic(o.out, xml);
  std::cout << "MJCF -> " << o.out << "\n";
}

}  // namespace

void registerSimulateCommands(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* s = app.add_subcommand("simulate", "Fly a planned trajectory in the MuJoCo simulator");
  addPlannerOptions(s, &o->files);
  s->add_option("--sim", o->sim_file, "Simulator settings (YAML)");
  s->add_option("trajectory", o->trajectory, "Trajectory file written by talon plan");
  s->add_option("--seed", o->seed, "Scene randomization seed");
  s->add_option("--out", o->out, "Outcome JSON");
  s->add_option("--log", o->log, "Per-step log (CSV, 100 Hz)");
  s->add_option("--plot", o->plot, "Plot of tracking error, gripper and object height (PNG)");
  s->add_option("--frames", o->frames, "Directory for rendered frames (approach, touch, lift)");
  s->add_option("--batch", o->batch, "File listing 'trajectory [seed [outcome]]' per line");
  s->add_option("--jobs", o->jobs, "Parallel rollouts for --batch (default: all cores)");
  s->callback([o] { runSimulate(*o); });

  auto e = std::make_shared<ExportOptions>();
  CLI::App* simc = app.add_subcommand("sim", "Simulator utilities");
  simc->require_subcommand(1);
  CLI::App* ex = simc->add_subcommand("export-mjcf", "Write the generated MJCF for inspection");
  addPlannerOptions(ex, &e->files);
  ex->add_option("--sim", e->sim_file, "Simulator settings (YAML)");
  ex->add_option("--start", e->start, "Platform position X,Y,Z in the file [m]");
  ex->add_option("--out", e->out, "Output MJCF")->required();
  ex->callback([e] { runExport(*e); });
}

}  // namespace talon::cli
