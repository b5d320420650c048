#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/sim/report.h"
#include "talon/view/viewer.h"

namespace talon::cli {

namespace {

struct ViewOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string trajectory;
  std::string rollout;
  std::string outcome;
  std::string out;
  std::string title;
};

void runView(const ViewOptions& o) {
  checkOutputs({o.out});
  refuseOverwritingInputs(o.out, {o.trajectory, o.rollout, o.outcome});
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::SimSettings sim = sim::loadSimSettings(o.sim_file);
  // Inputs are checked as the simulator checks them: a file that does not re-derive from its
  // z, or a log that is not this build's, is refused, never drawn.
  const planner::TrajectoryFile trajectory = planner::readTrajectoryFile(o.trajectory, pipeline);
  std::vector<sim::LogRow> log;
  if (!o.rollout.empty()) {
    log = sim::readLogCsv(o.rollout);
    if (const std::string why = view::rolloutMismatch(trajectory.reference, log); !why.empty())
      throw InputError(o.rollout + ": not a rollout of " + o.trajectory + ": " + why);
  }
  const nlohmann::json outcome =
      o.outcome.empty() ? nlohmann::json() : sim::readOutcomeFile(o.outcome);
  view::ViewInput input;
  input.title = !o.title.empty() ? o.title : o.trajectory;
  input.trajectory = &trajectory;
  input.rollout = o.rollout.empty() ? nullptr : &log;
  input.outcome = o.outcome.empty() ? nullptr : &outcome;
  const std::string page =
      view::viewPage(readFile(view::viewerTemplatePath()), readFile(view::viewerBundlePath()),
                     view::viewData(pipeline, sim, input));
  writeFileAtomic(o.out, page);
  std::cout << fmt::format(
      "viewer ({} planned samples{}, {:.0f} kB) -> {}\n", trajectory.reference.size(),
      log.empty() ? "" : fmt::format(", {} flown", log.size()), page.size() / 1024.0, o.out);
}

}  // namespace

void registerViewCommands(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* v = app.add_subcommand(
      "view", "Write a self-contained HTML page that shows a trajectory (and a rollout) in 3-D");
  addPlannerOptions(v, &o->files);
  v->add_option("--sim", o->sim_file, "Simulator settings (YAML; gripper timing)");
  v->add_option("trajectory", o->trajectory, "Trajectory file written by talon plan")->required();
  v->add_option("--rollout", o->rollout, "Rollout log (talon simulate --log) to show as flown");
  v->add_option("--outcome", o->outcome, "Rollout outcome (talon simulate --out) for the legend");
  v->add_option("--title", o->title, "Page title (default: the trajectory file)");
  v->add_option("--out", o->out, "Output HTML page")->required();
  v->callback([o] { runView(*o); });
}

}  // namespace talon::cli
