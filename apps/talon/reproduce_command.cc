// `talon reproduce`: every experiment from the shipped models (experiments/reproduce.h).
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/experiments/reproduce.h"
#include "talon/train/mpi.h"

namespace talon::cli {

void registerReproduceCommands(CLI::App& app) {
  auto o = std::make_shared<experiments::ReproduceOptions>();
  CLI::App* r = app.add_subcommand(
      "reproduce",
      "Every experiment of the paper (landscape, Q1-Q5, waypoint count) from the shipped models; "
      "resumable (finished experiments are skipped)");
  r->add_option("--scale", o->scale, "small (2,000 scenes per experiment) or paper (5,000)")
      ->check(CLI::IsMember({"small", "paper"}));
  r->add_option("--out", o->out, "Output directory (default: out/reproduce-SCALE)");
  r->add_option("--jobs", o->jobs, "Threads per experiment (default: all cores)");
  r->add_option("--update-doc", o->update_doc,
                "Also replace the generated block of this Markdown file (docs/RESULTS.md) and "
                "copy the figures beside it");
  r->add_flag("--list", o->list, "Only print the commands");
  r->add_option("--only", o->only, "Comma-separated experiments to run (default: all; see --list)");
  r->callback([o, r] {
    experiments::ReproduceOptions opts = *o;
    if (r->count("--out") == 0) opts.out = "out/reproduce-" + opts.scale;
    opts.quiet = quietInvocation();
    const experiments::ReproduceStatus s =
        experiments::runReproduce(opts, learn::processPartition(),
                                  [](const std::string& line) { std::cout << line << std::endl; });
    if (s.exit_code == 1) throw NotPassed(s.message);
    if (s.exit_code == 2) throw InputError(s.message);
    if (s.exit_code != 0) throw std::runtime_error(s.message);
  });
}

}  // namespace talon::cli
