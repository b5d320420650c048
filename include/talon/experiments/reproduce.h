/// @file
/// `talon reproduce`: every experiment of the paper from the shipped models, one after another,
/// each by the running program's own subcommand (so a table here is the table of the command
/// the docs name), resumable: an experiment whose outputs were finished with the same command
/// and the same models and settings (`done.json`) is skipped. Under mpirun the experiments are
/// spread over the ranks and rank 0 writes the report after all are done.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "talon/experiments/scale.h"
#include "talon/learn/partition.h"

namespace talon::experiments {

/// What to reproduce.
struct ReproduceOptions {
  Scale scale = Scale::kSmall;  ///< 2,000 scenes per experiment or the paper's 5,000
  std::string out;              ///< output folder
  int jobs = 0;                 ///< threads per experiment (0: all cores)
  std::string update_doc;       ///< a Markdown file whose generated block is replaced
  bool list = false;            ///< only print the commands
  std::string only;             ///< comma-separated experiment names (empty: all)
  bool quiet = false;           ///< the children run with --quiet
};

/// One experiment.
struct Experiment {
  std::string name;                 ///< folder under OUT
  std::string title;                ///< section title
  std::vector<std::string> argv;    ///< the talon subcommand and its options
  std::string report;               ///< its Markdown table (relative to OUT)
  std::string figure;               ///< its PNG (relative to OUT)
  std::vector<std::string> models;  ///< the shipped models it reads (models/NAME)
};

/// The experiments of @p scale writing under @p out, with @p jobs threads each.
std::vector<Experiment> reproduceExperiments(Scale scale, const std::string& out, int jobs);

/// How a run ended: 0, or the exit code of the experiment that failed with a message.
struct ReproduceStatus {
  int exit_code = 0;
  std::string message;
};

/// Runs (or with list, prints) the experiments of @p o on this process of @p partition;
/// @p note gets every line of news. Throws InputError for bad options.
ReproduceStatus runReproduce(const ReproduceOptions& o, const learn::Partition& partition,
                             const std::function<void(const std::string&)>& note);

}  // namespace talon::experiments
