// `talon mission FILE` and `talon eval mission FILE` (issue 24).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/experiments/mission_eval.h"
#include "talon/mission/mission.h"
#include "talon/mission/run.h"
#include "talon/mission/view.h"
#include "talon/sim/render.h"
#include "talon/sim/report.h"
#include "talon/view/plot.h"

namespace talon::cli {

namespace {

struct MissionCommand {
  std::string file;
  std::uint64_t seed = 0;
  std::string out = "out/mission";
  int runs = 50;
  int jobs = 0;
  std::string eval_out;
  std::string frames;
  bool frames_given = false;
};

// A mission name (config/missions/NAME.yaml) or a file.
std::string missionFile(const std::string& text) {
  if (text.empty()) throw InputError("give a mission file or the name of one in config/missions");
  if (std::filesystem::exists(text) || text.find('/') != std::string::npos ||
      (text.size() > 5 && text.substr(text.size() - 5) == ".yaml"))
    return text;
  return mission::missionPath(text);
}

// Throws InputError when an output is the mission file or one of the files its legs are
// planned and flown with (talon::refuseOverlappingFiles), or two outputs are one file.
void refuseOverInputs(const std::vector<std::string>& outputs, const mission::Mission& m) {
  std::vector<NamedPath> out, in = {{"mission", m.source}};
  for (const std::string& path : outputs)
    out.push_back({"output", path});
  const mission::MissionFiles files;
  for (const deploy::SessionFiles* f : {&files.grasp, &files.place})
    for (const NamedPath& p : f->named())
      in.push_back(p);
  refuseOverlappingFiles(out, in);
}

void runMission(const MissionCommand& o) {
  const mission::Mission m = mission::loadMission(missionFile(o.file));
  const std::string json = o.out + "/mission.json", log_csv = o.out + "/log.csv",
                    png = o.out + "/mission.png", html = o.out + "/view.html";
  refuseOverInputs({json, log_csv, png, html}, m);
  checkOutputs({json, log_csv, png, html}, true);
  mission::ObjectPaths paths;
  std::vector<sim::LogRow> log;
  mission::MissionOptions options;
  options.log = &log;
  options.paths = &paths;
  Progress progress("mission " + m.name);
  options.on_leg = [&](const mission::LegReport& l) {
    progress(l.leg + 1, static_cast<int>(m.legs.size()),
             fmt::format("leg {} {} {}", l.leg + 1, enumName(l.kind), l.object));
  };
  std::unique_ptr<sim::FrameRenderer> renderer;
  if (o.frames_given && o.frames.empty()) throw InputError("--frames: give a folder");
  if (!o.frames.empty()) {
    checkWritable(o.frames + "/frame.png", true);
    // Every 0.5 s of the flight, on the platform, from 4 m and 55 deg above (over the trees).
    renderer = std::make_unique<sim::FrameRenderer>(
        o.frames, sim::FrameWindow{0.0, 1e4, 0.5, "platform", 4.0, -55.0, -0.4});
    options.observer = [&](const mjModel_* model, const mjData_* data, double t) {
      renderer->observe(model, data, t);
    };
  }
  const mission::MissionReport r = mission::flyMission(m, {}, o.seed, options);
  // All outputs or none; the picture is drawn from the staged files.
  StagedOutputs files;
  const std::string staged_json = files.write(json, mission::missionJson(r).dump(1) + "\n");
  const std::string staged_log = files.write(log_csv, sim::logCsv(log));
  view::plot("plot_mission.py", {staged_json, staged_log, files.temporary(png)});
  const robot::RobotParams robot =
      robot::loadRobotParams(mission::MissionFiles{}.grasp.planner.robot);
  files.write(
      html,
      mission::missionPage(mission::missionViewData(
          robot, m, r, log, paths,
          fmt::format("{} (seed {}): {}", m.name, o.seed, r.success() ? "completed" : "stopped"))));
  files.commit();
  std::cout << mission::missionSummary(r) << "\n-> " << json << ", " << log_csv << ", " << png
            << ", " << html << "\n";
  if (renderer) std::cout << renderer->written() << " frames -> " << o.frames << "\n";
}

void runEvalMission(const MissionCommand& o) {
  const mission::Mission m = mission::loadMission(missionFile(o.file));
  if (o.runs < 1) throw InputError("--runs must be at least 1");
  if (o.seed > std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(o.runs - 1))
    throw InputError("--seed: the runs' seeds (seed, seed + 1, ...) would pass 2^64 - 1");
  const std::string out = o.eval_out.empty() ? "out/eval-mission-" + m.name + ".json" : o.eval_out;
  const EvalOutputs files_out = EvalOutputs::of(out);
  const std::string &md = files_out.md, &png = files_out.png;
  refuseOverInputs({out, md, png}, m);
  checkOutputs({out, md, png}, true);
  const experiments::MissionEval e = experiments::evalMission(
      m, {}, o.seed, o.runs, threadCount(o.jobs), Progress("eval mission " + m.name));
  const std::string table = experiments::missionEvalMarkdown(e);
  StagedOutputs files;
  const std::string staged = files.write(out, experiments::missionEvalJson(e).dump(1) + "\n");
  files.write(md, table);
  view::plot("plot_mission.py", {staged, files.temporary(png)});
  files.commit();
  std::cout << table << "-> " << out << ", " << md << ", " << png << "\n";
}

}  // namespace

void registerMissionCommands(CLI::App& app) {
  auto o = std::make_shared<MissionCommand>();
  CLI::App* mission = app.add_subcommand(
      "mission",
      "Plan and fly a mission (config/missions/NAME.yaml): every leg with the deployed planner, "
      "all legs in one continuous MuJoCo flight");
  mission->add_option("file", o->file, "Mission file, or a name in config/missions")->required();
  mission->add_option("--seed", o->seed, "Simulator seed (object yaw, perception errors)");
  mission->add_option("--out", o->out,
                      "Output folder: mission.json, log.csv, mission.png, view.html");
  mission->add_option("--frames", o->frames,
                      "Directory for rendered frames of the flight, every 0.5 s (frame_*.ppm; "
                      "tools/frames_to_png.py DIR --grid makes PNGs and a sheet)");
  mission->callback([o, mission] {
    o->frames_given = mission->count("--frames") > 0;
    runMission(*o);
  });

  CLI::App* eval = app.get_subcommand("eval");
  auto e = std::make_shared<MissionCommand>();
  CLI::App* em = eval->add_subcommand(
      "mission",
      "Fly a mission over --runs simulator seeds: legs and missions succeeded, offsets, "
      "times (table and JSON)");
  em->add_option("file", e->file, "Mission file, or a name in config/missions")->required();
  em->add_option("--runs", e->runs, "Number of seeds (seed, seed+1, ...)");
  em->add_option("--seed", e->seed, "First seed");
  em->add_option("--jobs", e->jobs, "Threads (0: all cores)");
  em->add_option("--out", e->eval_out,
                 "Output JSON (default out/eval-mission-NAME.json; a .md table and a .png beside "
                 "it)");
  em->callback([e] { runEvalMission(*e); });
}

}  // namespace talon::cli
