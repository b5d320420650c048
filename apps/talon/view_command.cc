#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/file_io.h"
#include "talon/view/viewer.h"

namespace talon::cli {

void registerViewCommands(CLI::App& app) {
  struct Options {
    deploy::SessionFiles files;
    view::ViewFiles view;
    std::string out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* v = app.add_subcommand(
      "view", "Write a self-contained HTML page that shows a trajectory (and a rollout) in 3-D");
  addSessionOptions(v, &o->files, kPlannerFiles | kSimFile);
  v->add_option("trajectory", o->view.trajectory, "Trajectory file written by talon plan")
      ->required();
  v->add_option("--rollout", o->view.rollout,
                "Rollout log (talon simulate --log) to show as flown");
  v->add_option("--outcome", o->view.outcome,
                "Rollout outcome (talon simulate --out) for the legend");
  v->add_option("--title", o->view.title, "Page title (default: the trajectory file)");
  v->add_option("--out", o->out, "Output HTML page")->required();
  v->callback([o] {
    checkOutputs({o->out});
    refuseOverwritingInputs(o->out, {o->view.trajectory, o->view.rollout, o->view.outcome});
    const deploy::Session session(o->files);
    std::string summary;
    const std::string page =
        view::pageOf(session.pipeline(), session.simSettings(), o->view, &summary);
    writeFileAtomic(o->out, page);
    std::cout << fmt::format("viewer ({}, {:.0f} kB) -> {}\n", summary, page.size() / 1024.0,
                             o->out);
  });
}

}  // namespace talon::cli
