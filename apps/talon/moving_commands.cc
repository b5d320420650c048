// `talon moving` and `talon eval moving` (issue 25): a grasp of a moving object, open loop or
// replanned in the closed loop.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/deploy/replanner.h"
#include "talon/experiments/bench.h"
#include "talon/experiments/moving_eval.h"
#include "talon/sim/report.h"
#include "talon/view/plot.h"
#include "talon/view/viewer.h"

namespace talon::cli {

namespace {

struct MovingCommand {
  int condition = 0;
  std::uint64_t seed = 0;
  double speed_m_s = 0.3;
  bool change = false;
  bool open_loop = false;
  std::string out = "out/moving";
  int conditions = 100;
  int jobs = 0;
  std::string eval_out = "out/eval-moving.json";
};

deploy::SessionFiles movingFiles() {
  return deploy::SessionFiles::forTask(scene::TaskKind::kMoving);
}

void runMoving(const MovingCommand& o) {
  if (!(std::isfinite(o.speed_m_s) && o.speed_m_s >= 0.0))
    throw InputError("--speed must be a finite speed >= 0 m/s");
  const deploy::Session session(movingFiles());
  const planner::Pipeline& pipeline = session.pipeline();
  if (o.speed_m_s > pipeline.scene().motion.speed_max_m_s + 1e-12)
    throw InputError(fmt::format("--speed {} m/s is beyond the scene's {} m/s", o.speed_m_s,
                                 pipeline.scene().motion.speed_max_m_s));
  if (o.condition < 0) throw InputError("--condition must be >= 0");
  if (o.out.empty()) throw InputError("--out: give an output folder");
  if (o.seed > std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(o.condition))
    throw InputError("--seed: the flight's simulator seed (seed + condition) would pass 2^64 - 1");
  const std::string json = o.out + "/moving.json", log_csv = o.out + "/log.csv",
                    html = o.out + "/view.html";
  for (const std::string& path : {json, log_csv, html})
    session.refuseOutputOverInput(path, "--out");
  checkOutputs({json, log_csv, html}, true);
  const scene::Condition c = deploy::movingCondition(
      pipeline, o.seed, static_cast<std::uint64_t>(o.condition), o.speed_m_s);
  std::vector<sim::LogRow> log;
  sim::RunOptions options;
  options.log = &log;
  const deploy::MovingFlight f =
      deploy::flyMoving(session, c, o.seed + static_cast<std::uint64_t>(o.condition), o.change,
                        !o.open_loop, options);
  nlohmann::ordered_json doc = deploy::movingJson(f, c, o.seed, !o.open_loop);
  doc["condition_index"] = o.condition;
  const std::string title =
      fmt::format("moving box at {:.2f} m/s{}, {} (condition {}, seed {}): {}", o.speed_m_s,
                  o.change ? " with a change" : "", o.open_loop ? "open loop" : "replanned",
                  o.condition, o.seed, sim::failureName(f.outcome.failure));
  StagedOutputs files;
  files.write(json, doc.dump(1) + "\n");
  files.write(log_csv, sim::logCsv(log));
  files.write(
      html, view::viewPage(readFile(view::viewerTemplatePath()), readFile(view::viewerBundlePath()),
                           view::movingViewData(pipeline, log, f.references, title, f.outcome)));
  files.commit();
  int switched = 0, late = 0;
  for (const deploy::ReplanRecord& r : f.records) {
    switched += r.result == "switched";
    late += r.result == "late";
  }
  std::cout << sim::outcomeLine(f.outcome) << "\n"
            << f.records.size() << " plans (" << switched << " switched in, " << late
            << " late)\n-> " << json << ", " << log_csv << ", " << html << "\n";
}

void runEvalMoving(const MovingCommand& o) {
  if (o.conditions < 1) throw InputError("--conditions must be at least 1");
  if (o.seed >
      std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(o.conditions - 1))
    throw InputError("--seed: the conditions' seeds (seed, seed + 1, ...) would pass 2^64 - 1");
  const deploy::Session session(movingFiles());
  const std::string& out = o.eval_out;
  const EvalOutputs files_out = EvalOutputs::of(out);
  const std::string &md = files_out.md, &png = files_out.png;
  for (const std::string& path : {out, md, png})
    session.refuseOutputOverInput(path, "--out");
  checkOutputs({out, md, png}, true);
  const experiments::MovingEval e =
      experiments::evalMoving(session, o.conditions, o.seed, experiments::kMovingSpeeds,
                              threadCount(o.jobs), Progress("eval moving"));
  const std::string table = experiments::movingEvalMarkdown(e);
  StagedOutputs files;
  const std::string staged = files.write(out, experiments::movingEvalJson(e).dump(1) + "\n");
  files.write(md, table);
  view::plot("plot_moving.py", {staged, files.temporary(png)});
  files.commit();
  std::cout << table << "-> " << out << ", " << md << ", " << png << "\n";
}

}  // namespace

void registerMovingCommands(CLI::App& app) {
  auto o = std::make_shared<MovingCommand>();
  CLI::App* moving = app.add_subcommand(
      "moving",
      "Grasp a moving box (config/scenes/moving.yaml): the robot hovers at the start of condition "
      "--condition, plans from the observed object and replans at 50 Hz as it flies");
  moving->add_option("--condition", o->condition, "Condition index of the scene's sampler")
      ->check(CLI::Range(0, 1000000));
  moving->add_option("--seed", o->seed, "Sampler and simulator seed");
  moving->add_option("--speed", o->speed_m_s,
                     "Object speed [m/s] (its heading is the condition's)");
  moving->add_flag("--change", o->change,
                   "The cart changes speed and heading once during the approach");
  moving->add_flag("--open-loop", o->open_loop, "One plan at the start, no replanning");
  moving->add_option("--out", o->out, "Output folder: moving.json, log.csv, view.html");
  moving->callback([o] { runMoving(*o); });

  CLI::App* eval = app.get_subcommand("eval");
  auto e = std::make_shared<MovingCommand>();
  CLI::App* em = eval->add_subcommand(
      "moving",
      "Grasp moving boxes at 0, 0.1, 0.2, 0.3, 0.5 m/s, with and without a mid-approach change, "
      "open loop and replanned: success, replanning latency (table, figure and JSON)");
  em->add_option("--conditions", e->conditions, "Conditions per speed, change and method")
      ->check(CLI::Range(1, 100000));
  em->add_option("--seed", e->seed, "Sampler seed; condition k flies with seed + k");
  em->add_option("--jobs", e->jobs, "Threads (0: all cores)")->check(CLI::Range(0, 1024));
  em->add_option("--out", e->eval_out,
                 "Output JSON (default out/eval-moving.json; a .md table and a .png beside it)");
  em->callback([e] { runEvalMoving(*e); });

  CLI::App* bench = app.get_subcommand("bench");
  auto b = std::make_shared<MovingCommand>();
  b->conditions = 50;
  CLI::App* br = bench->add_subcommand(
      "replan", "Receding-horizon replanning of moving grasps on one thread: latency per replan");
  br->add_option("--flights", b->conditions, "Number of flights")->check(CLI::Range(1, 100000));
  br->add_option("--seed", b->seed, "Condition seed; flight k flies with seed + k");
  br->add_option("--speed", b->speed_m_s, "Object speed [m/s]")->check(CLI::Range(0.0, 10.0));
  br->add_flag("--change", b->change, "With the mid-approach change");
  br->callback([b] {
    if (!std::isfinite(b->speed_m_s)) throw InputError("--speed must be a finite speed");
    if (b->seed >
        std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(b->conditions - 1))
      throw InputError("--seed: the flights' seeds (seed, seed + 1, ...) would pass 2^64 - 1");
    const deploy::Session session(movingFiles());
    std::cout << experiments::benchReplanJson(session, b->conditions, b->seed, b->speed_m_s,
                                              b->change, Progress("bench replan"))
                     .dump(2)
              << std::endl;
  });
}

}  // namespace talon::cli
