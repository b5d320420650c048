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
#include "talon/planner/trajectory_file.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/render.h"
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

nlohmann::ordered_json outcomeJson(const sim::Outcome& o, const std::string& trajectory,
                                   std::uint64_t seed) {
  return {{"trajectory", trajectory},
          {"seed", seed},
          {"contact", o.contact},
          {"lift", o.lift},
          {"complete", o.complete},
          {"failure", sim::failureName(o.failure)},
          {"detail", o.detail},
          {"scene",
           {{"object_mass_kg", o.scene.object_mass_kg},
            {"friction", o.scene.friction},
            {"offset_m", {o.scene.offset_m.x(), o.scene.offset_m.y()}}}},
          {"metrics",
           {{"touch_time_s", o.touch_time_s},
            {"ee_offset_at_touch_m", o.ee_offset_at_touch_m},
            {"tracking_rms_m", o.tracking_rms_m},
            {"tracking_max_m", o.tracking_max_m},
            {"ee_tracking_max_m", o.ee_tracking_max_m},
            {"peak_thrust_n", o.peak_thrust_n},
            {"object_lift_max_m", o.object_lift_max_m},
            {"simulated_s", o.simulated_s}}}};
}

void writeLog(const std::string& path, const std::vector<sim::LogRow>& log) {
  std::ostringstream s;
  s << "t,p_ref_x,p_ref_y,p_ref_z,p_x,p_y,p_z,ee_ref_x,ee_ref_y,ee_ref_z,ee_x,ee_y,ee_z,object_x,"
       "object_y,object_z,"
       "joint0,joint1,joint2,tilt_deg,thrust_n,gripper_m,finger_contacts\n";
  for (const auto& r : log)
    s << fmt::format(
        "{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}"
        ","
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.5f},{}\n",
        r.t, r.p_ref.x(), r.p_ref.y(), r.p_ref.z(), r.p.x(), r.p.y(), r.p.z(), r.ee_ref_W.x(),
        r.ee_ref_W.y(), r.ee_ref_W.z(), r.ee_W.x(), r.ee_W.y(), r.ee_W.z(), r.object_W.x(),
        r.object_W.y(), r.object_W.z(), r.joints.x(), r.joints.y(), r.joints.z(), r.tilt_deg,
        r.thrust_n, r.gripper, r.finger_contacts);
  writeFileAtomic(path, s.str());
}

struct Job {
  std::string trajectory;
  std::uint64_t seed;
  std::string out;
};

std::vector<Job> readBatch(const std::string& path, std::uint64_t default_seed) {
  std::istringstream in(readFile(path));
  std::vector<Job> jobs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    Job job;
    job.seed = default_seed;
    ls >> job.trajectory;
    std::string seed_text;
    if (ls >> seed_text) {
      try {
        job.seed = std::stoull(seed_text);
      } catch (const std::exception&) {
        throw InputError(
            fmt::format("{}:{}: seed '{}' is not a non-negative integer", path, number, seed_text));
      }
    }
    if (!(ls >> job.out)) job.out = job.trajectory + ".outcome.json";
    jobs.push_back(job);
  }
  if (jobs.empty()) throw InputError(path + ": no trajectories listed");
  return jobs;
}

void runBatch(const SimulateOptions& o, const planner::Pipeline& pipeline,
              const sim::Simulator& simulator) {
  if (!o.trajectory.empty()) throw InputError("give a trajectory file or --batch LIST, not both");
  const std::vector<Job> jobs = readBatch(o.batch, o.seed);
  const int n_threads = threadCount(o.jobs);
  std::atomic<int> done{0}, complete{0};
  std::mutex mutex;
  std::vector<std::string> errors;
  Progress progress("simulate");
  parallelFor(
      static_cast<int>(jobs.size()), n_threads, [] { return 0; },
      [&](int, int i) {
        try {
          const planner::TrajectoryFile f = planner::readTrajectoryFile(jobs[i].trajectory, pipeline);
          const sim::Outcome out = simulator.run(f.reference, jobs[i].seed);
          writeFileAtomic(jobs[i].out,
                          outcomeJson(out, jobs[i].trajectory, jobs[i].seed).dump(1) + "\n");
          complete += out.complete;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          errors.push_back(e.what());
        }
        const int d = ++done;
        std::lock_guard<std::mutex> lock(mutex);
        progress(d, static_cast<int>(jobs.size()));
      });
  std::cout << fmt::format("{} rollouts, {} complete, {} errors ({} threads)\n", jobs.size(),
                           complete.load(), errors.size(), n_threads);
  if (!errors.empty())
    throw InputError(
        fmt::format("{} trajectories failed to load, first: {}", errors.size(), errors.front()));
}

void runSingle(const SimulateOptions& o, const planner::Pipeline& pipeline,
               const sim::Simulator& simulator) {
  if (o.trajectory.empty())
    throw InputError("give a trajectory file (talon plan --out) or --batch LIST");
  if (o.out.empty()) throw InputError("--out is required for a single rollout");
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
  writeFileAtomic(o.out, outcomeJson(out, o.trajectory, o.seed).dump(1) + "\n");
  std::cout << fmt::format(
      "contact {} lift {} complete {}  failure {}{}  (mass {:.3f} kg, friction {:.2f}, touch "
      "offset {:.1f} mm, tracking rms {:.1f} mm) -> {}\n",
      out.contact, out.lift, out.complete, sim::failureName(out.failure),
      out.detail.empty() ? "" : " (" + out.detail + ")", out.scene.object_mass_kg,
      out.scene.friction, 1e3 * out.ee_offset_at_touch_m, 1e3 * out.tracking_rms_m, o.out);
  const std::string log_path = !o.log.empty() ? o.log : o.plot + ".csv";
  if (want_log) writeLog(log_path, log);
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
  s->add_option("--sim", o->sim_file, "Simulator settings (YAML)")->capture_default_str();
  s->add_option("trajectory", o->trajectory, "Trajectory file written by talon plan");
  s->add_option("--seed", o->seed, "Scene randomization seed")->capture_default_str();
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
  ex->add_option("--sim", e->sim_file, "Simulator settings (YAML)")->capture_default_str();
  ex->add_option("--start", e->start, "Platform position X,Y,Z in the file [m]")
      ->capture_default_str();
  ex->add_option("--out", e->out, "Output MJCF")->required();
  ex->callback([e] { runExport(*e); });
}

}  // namespace talon::cli
