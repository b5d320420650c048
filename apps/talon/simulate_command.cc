#include <fmt/format.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/render.h"
#include "talon/sim/simulator.h"

namespace talon::cli {

namespace {

struct SimulateOptions {
  PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string trajectory;
  std::uint64_t seed = 0;
  std::string out;
  std::string log;
  std::string frames;
  std::string plot;
  std::string batch;
  int jobs = 0;
  bool scene_given = false;
};

Vec3 vec3(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError(what + ": expected [x, y, z]");
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

sim::Reference readReference(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.contains("samples") || !j.contains("grasp_time"))
    throw InputError(
        path +
        ": not a trajectory file (no \"samples\" or \"grasp_time\"; write it with talon plan)");
  const auto& s = j["samples"];
  sim::Reference r;
  r.rate_hz = s.value("rate_hz", 100.0);
  r.grasp_time_s = j["grasp_time"].get<double>();
  const std::size_t n = s["p_b"].size();
  if (n < 2) throw InputError(path + ": fewer than two samples");
  for (const char* key : {"p_b", "v_b", "a_b", "j_b", "ep_D", "ev_D"})
    if (!s.contains(key) || s[key].size() != n)
      throw InputError(path + ": samples." + key + " missing or of the wrong length");
  for (std::size_t k = 0; k < n; ++k) {
    r.p_b.push_back(vec3(s["p_b"][k], path));
    r.v_b.push_back(vec3(s["v_b"][k], path));
    r.a_b.push_back(vec3(s["a_b"][k], path));
    r.j_b.push_back(vec3(s["j_b"][k], path));
    r.p_D.push_back(vec3(s["ep_D"][k], path));
    r.v_D.push_back(vec3(s["ev_D"][k], path));
  }
  for (std::size_t k = 0; k < n; ++k)
    if (!r.p_b[k].allFinite() || !r.p_D[k].allFinite())
      throw InputError(path + ": non-finite samples");
  return r;
}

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

void runSimulate(const SimulateOptions& o) {
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const sim::SimSettings settings = sim::loadSimSettings(o.sim_file);
  const sim::Simulator simulator(setup.robot, setup.scene, settings);
  if (!o.batch.empty()) {
    if (!o.trajectory.empty()) throw InputError("give a trajectory file or --batch LIST, not both");
    const std::vector<Job> jobs = readBatch(o.batch, o.seed);
    const int n_threads = threadCount(o.jobs);
    std::atomic<int> done{0}, complete{0};
    std::mutex error_mutex;
    std::vector<std::string> errors;
    parallelFor(
        static_cast<int>(jobs.size()), n_threads, [] { return 0; },
        [&](int, int i) {
          try {
            const sim::Outcome out = simulator.run(readReference(jobs[i].trajectory), jobs[i].seed);
            writeFileAtomic(jobs[i].out,
                            outcomeJson(out, jobs[i].trajectory, jobs[i].seed).dump(1) + "\n");
            complete += out.complete;
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(error_mutex);
            errors.push_back(e.what());
          }
          const int d = ++done;
          if (d % 10 == 0 || d == static_cast<int>(jobs.size()))
            std::cerr << fmt::format("\rsimulate: {}/{} rollouts", d, jobs.size()) << std::flush;
        });
    std::cerr << "\n";
    std::cout << fmt::format("{} rollouts, {} complete, {} errors ({} threads)\n", jobs.size(),
                             complete.load(), errors.size(), n_threads);
    if (!errors.empty())
      throw InputError(
          fmt::format("{} trajectories failed to load, first: {}", errors.size(), errors.front()));
    return;
  }
  if (o.trajectory.empty())
    throw InputError("give a trajectory file (talon plan --out) or --batch LIST");
  if (o.out.empty()) throw InputError("--out is required for a single rollout");
  const sim::Reference ref = readReference(o.trajectory);
  std::vector<sim::LogRow> log;
  const bool want_log = !o.log.empty() || !o.plot.empty();
  std::unique_ptr<sim::FrameRenderer> renderer;
  sim::StepObserver observer;
  if (!o.frames.empty()) {
    renderer = std::make_unique<sim::FrameRenderer>(simulator, o.frames, ref.grasp_time_s);
    observer = [&](const mjModel_* m, const void* d, double t) { renderer->observe(m, d, t); };
  }
  const sim::Outcome out = simulator.run(ref, o.seed, want_log ? &log : nullptr, observer);
  writeFileAtomic(o.out, outcomeJson(out, o.trajectory, o.seed).dump(1) + "\n");
  std::cout << fmt::format(
      "contact {} lift {} complete {}  failure {}{}  (mass {:.3f} kg, friction {:.2f}, touch "
      "offset {:.1f} mm, "
      "tracking rms {:.1f} mm) -> {}\n",
      out.contact, out.lift, out.complete, sim::failureName(out.failure),
      out.detail.empty() ? "" : " (" + out.detail + ")", out.scene.object_mass_kg,
      out.scene.friction, 1e3 * out.ee_offset_at_touch_m, 1e3 * out.tracking_rms_m, o.out);
  const std::string log_path = !o.log.empty() ? o.log : o.plot + ".csv";
  if (want_log) writeLog(log_path, log);
  if (!o.plot.empty()) {
    const std::string command = fmt::format("/usr/bin/python3 '{}/tools/plot_rollout.py' '{}' '{}'",
                                            TALON_SOURCE_DIR, log_path, o.plot);
    if (std::system(command.c_str()) != 0)
      throw InputError("--plot: the plotter failed (needs matplotlib)");
    std::cout << "plot -> " << o.plot << "\n";
  }
  if (renderer) std::cout << renderer->written() << " frames -> " << o.frames << "\n";
}

struct ExportOptions {
  PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string out;
  std::string start = "0,0,2";
};

void runExport(const ExportOptions& o) {
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const sim::SimSettings settings = sim::loadSimSettings(o.sim_file);
  const std::string xml =
      sim::buildMjcf(setup.robot, setup.scene, settings, parseVec3(o.start, "--start"));
  const sim::Simulator check(setup.robot, setup.scene,
                             settings);  // compiles it: errors surface here
  writeFileAtomic(o.out, xml);
  std::cout << "MJCF -> " << o.out << "\n";
}

}  // namespace

void registerSimulateCommands(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* s = app.add_subcommand("simulate", "Fly a planned trajectory in the MuJoCo simulator");
  o->files.addOptions(s);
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
  e->files.addOptions(ex);
  ex->add_option("--sim", e->sim_file, "Simulator settings (YAML)")->capture_default_str();
  ex->add_option("--start", e->start, "Platform position X,Y,Z in the file [m]")
      ->capture_default_str();
  ex->add_option("--out", e->out, "Output MJCF")->required();
  ex->callback([e] { runExport(*e); });
}

}  // namespace talon::cli
