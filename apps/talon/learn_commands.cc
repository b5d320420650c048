// The learned parts: `talon dataset offline|critic`, `talon train prior|critic` and
// `talon evolve` (Online Evolution, with the Q3 execution gate).
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"
#include "talon/experiments/critic_labels.h"
#include "talon/experiments/feedback.h"
#include "talon/opt/settings.h"
#include "talon/train/critic_trainer.h"
#include "talon/train/evolution.h"
#include "talon/train/mpi.h"
#include "talon/train/offline.h"
#include "talon/train/trainer.h"

namespace talon::cli {

namespace {

// The options of every command here (each registers the ones it takes).
struct LearnOptions {
  deploy::SessionFiles files;
  int conditions = 5000, scenes = -1, selected = 0, jobs = 0, epochs = 0;
  std::uint64_t seed = 100;
  bool seed_given = false, restart = false, merge_only = false, recovery_only = false;
  std::string out, data, from, checkpoint, report, parts;
  std::optional<experiments::Scale> scale;
  learn::Gate gate = learn::Gate::kNone;
  std::string offline = dataPath("models/prior-offline.safetensors");
  std::string evolution = learn::defaultEvolutionPath();
  train::PriorTrainSettings prior;
};

void runDataset(const LearnOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  train::OfflineDatasetStats stats;
  learn::TrajectoryDataset d = train::generateOfflineDataset(
      session.pipeline(), o.conditions, o.seed, threadCount(o.jobs), &stats, Progress("dataset"));
  d.attributes["command"] = invocation();
  d.save(o.out);
  std::cout << fmt::format("{} of {} conditions kept (J <= tau_J {}), data hash {} -> {}\n",
                           stats.kept, o.conditions,
                           session.pipeline().optimizer().calibration.tau_J, d.hash(), o.out);
}

void runTrainPrior(const LearnOptions& o) {
  train::checkTrainSettings(o.prior);
  checkOutputs({o.out});
  const learn::TrajectoryDataset d = learn::TrajectoryDataset::load(o.data);
  if (d.size() < 10)
    throw InputError(o.data + ": needs at least 10 rows, has " + std::to_string(d.size()));
  train::PriorTrainReport report;
  learn::TrajectoryPrior prior = train::trainPrior(
      d.c, d.u_star, opt::loadOptimizerSettings(opt::defaultOptimizerPath()).layout(), o.prior,
      &report, Progress("train: epochs (stops early)"));
  prior.metadata() = train::offlineMetadata(d, o.data, o.prior, report);
  prior.metadata()["command"] = invocation();
  prior.save(o.out);
  std::cout << fmt::format(
      "{} rows, {} epochs (best {}), train MSE {:.4f}, validation MSE {:.4f} -> {}\n", d.size(),
      report.epochs, report.best_epoch, report.train_loss, report.validation_loss, o.out);
}

void runEvolve(const LearnOptions& o) {
  if (o.selected < 0) throw InputError("--selected must be >= 1 (or absent: the config's)");
  const bool gated = o.gate == learn::Gate::kExecution;
  if (!gated && o.recovery_only) throw InputError("--recovery-only needs --gate execution");
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  learn::EvolutionSettings s = learn::loadEvolutionSettings(o.evolution);
  if (o.selected > 0) s.selected_target = o.selected;
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(o.from);
  const learn::Partition partition = train::processPartition();
  const bool lead = partition.rank == 0;  // only rank 0 reports and writes
  const learn::ExecutionGate gate =
      gated ? experiments::executionGate(session, o.recovery_only) : learn::ExecutionGate{};
  std::vector<train::RoundStats> history;
  Progress progress("evolve: selected inputs");
  learn::TrajectoryPrior online = train::evolve(
      offline, session.pipeline(), s, threadCount(o.jobs),
      o.checkpoint.empty() ? o.out + ".checkpoint" : o.checkpoint, &history,
      [&](const train::RoundStats& r) {
        if (lead)
          progress(std::min(r.total_selected, s.selected_target), s.selected_target,
                   train::roundLine(r, gate));
      },
      partition, o.restart, gate);
  if (!lead) return;
  train::markOnline(&online, offline, o.from, s, history, partition.size, gate, o.evolution);
  online.metadata()["command"] = invocation();
  online.save(o.out);
  std::cout << fmt::format("{} rounds, {} selected inputs -> {}\n", history.size(),
                           history.empty() ? 0 : history.back().total_selected, o.out);
}

void runLabels(const LearnOptions& o) {
  if (o.scale && o.scenes != -1) throw InputError("give --scale or --scenes, not both");
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  experiments::LabelJob job;
  job.scenes = o.scenes > 0
                   ? o.scenes
                   : experiments::labelScenes(o.scale.value_or(experiments::Scale::kSmall));
  job.seed = o.seed;
  job.offline_prior = o.offline;
  job.parts = o.parts.empty() ? o.out + ".parts" : o.parts;
  job.threads = threadCount(o.jobs);
  const learn::Partition partition = train::processPartition();
  critic::LabelDataset out = experiments::runLabelCollection(
      session, job, partition, o.restart, o.merge_only,
      [](const std::string& text) { std::cerr << text << "\n"; },
      progressBars(fmt::format("labels ({} candidates per scene):",
                               experiments::candidatesPerScene(session))));
  if (partition.rank != 0) return;  // the lead rank writes
  out.attributes["command"] = invocation();
  out.save(o.out);
  std::cout << experiments::labelSummary(out) << " -> " << o.out << "\n";
}

void runTrainCritic(const LearnOptions& o) {
  const std::string report = o.report.empty() ? o.out + ".quality.json" : o.report;
  const std::string stem = report.substr(0, report.rfind('.'));
  checkOutputs({o.out, report, stem + ".png"}, true);
  critic::CriticSettings settings = critic::loadCriticSettings(o.files.critic_config);
  if (o.seed_given) settings.train.seed = o.seed;
  if (o.epochs > 0) settings.train.max_epochs = o.epochs;
  train::CriticTraining t =
      train::trainCriticOnLabels(critic::LabelDataset::load(o.data), o.data, settings,
                                 deploy::loadDeploySettings(o.files.deploy_config).max_calls,
                                 Progress("train critic: member epochs (stop early)"));
  t.critic.metadata()["command"] = invocation();
  t.critic.save(o.out);
  t.report["model"] = o.out;
  writeOutput(report, t.report.dump(1) + "\n");
  view::plot("plot_critic_quality.py", {report, stem + ".png"});
  std::cout << train::trainingLine(t) << " -> " << o.out << ", " << report << "\n";
}

// A subcommand of @p parent running @p run with the options it registers.
CLI::App* command(CLI::App* parent, const std::string& name, const std::string& doc,
                  const std::shared_ptr<LearnOptions>& o, void (*run)(const LearnOptions&)) {
  CLI::App* c = parent->add_subcommand(name, doc);
  c->callback([o, run] { run(*o); });
  return c;
}

}  // namespace

void registerLearnCommands(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand("dataset", "Datasets of optimized trajectories");
  dataset->require_subcommand(1);
  auto d = std::make_shared<LearnOptions>();
  CLI::App* off =
      command(dataset, "offline", "Heuristic -> optimizer on N conditions; keep J <= tau_J (HDF5)",
              d, runDataset);
  addSessionOptions(off, &d->files, kPlannerFiles);
  off->add_option("--conditions", d->conditions, "Number of conditions");
  off->add_option("--seed", d->seed, "Condition seed");
  off->add_option("--out", d->out, "Output HDF5 file")->required();
  off->add_option("--jobs", d->jobs, "Threads (default: all cores)");

  auto l = std::make_shared<LearnOptions>();
  l->seed = 300;
  CLI::App* labels = command(
      dataset, "critic",
      "Critic labels: per scene the heuristic, Offline, Online, deploy-perturbed and Gaussian "
      "candidates, optimized, featurized and flown (HDF5; resumable, MPI-sharded)",
      l, runLabels);
  addSessionOptions(labels, &l->files, kAllFiles, &l->offline);
  labels->add_option("--offline", l->offline, "Offline prior");
  addChoice(labels, "--scale", &l->scale,
            "Scenes: 3,000 (< 1 h here) or the paper's 28,454 (default small)");
  labels->add_option("--scenes", l->scenes, "Number of scenes (instead of --scale)")
      ->check(CLI::Range(1, 100000000));
  labels->add_option("--seed", l->seed, "Condition seed (disjoint from the evaluation's 900)");
  labels->add_option("--out", l->out, "Output HDF5 file")->required();
  labels->add_option("--parts", l->parts,
                     "Folder of the finished chunks (default: OUT.parts); a run resumes from it");
  labels->add_option("--jobs", l->jobs, "Threads per process (default: all cores)");
  labels->add_flag("--restart", l->restart, "Discard finished chunks and start over");
  labels->add_flag("--merge-only", l->merge_only,
                   "Only join the finished chunks (after ranks ran as separate jobs)");

  CLI::App* train = app.add_subcommand("train", "Train learned components");
  train->require_subcommand(1);
  auto t = std::make_shared<LearnOptions>();
  CLI::App* prior =
      command(train, "prior", "Offline Supervised Learning of the trajectory prior (LibTorch)", t,
              runTrainPrior);
  prior->add_option("--data", t->data, "Dataset (talon dataset offline)")->required();
  prior->add_option("--out", t->out, "Output model (safetensors)")->required();
  prior->add_option("--seed", t->prior.seed, "Seed");
  prior->add_option("--epochs", t->prior.max_epochs, "Epoch limit");
  prior->add_option("--patience", t->prior.patience, "Early-stopping patience");

  auto c = std::make_shared<LearnOptions>();
  CLI::App* tc = command(train, "critic",
                         "Train the Execution-Aware Critic ensemble on a label file; calibrate "
                         "tau_EAC; report the held-out quality (LibTorch)",
                         c, runTrainCritic);
  tc->add_option("--data", c->data, "Labels (talon dataset critic)")->required();
  tc->add_option("--out", c->out, "Output model (safetensors)")->required();
  tc->add_option("--critic-config", c->files.critic_config, "Critic settings (YAML)");
  tc->add_option("--deploy-config", c->files.deploy_config, "Deployment rule (YAML): its calls");
  tc->add_option("--report", c->report,
                 "Quality report JSON (default: OUT.quality.json; a .png beside it)");
  tc->add_option("--seed", c->seed, "Seed (default: the config's)")->each([c](const std::string&) {
    c->seed_given = true;
  });
  tc->add_option("--epochs", c->epochs, "Epoch limit (default: the config's)")
      ->check(CLI::Range(1, 100000));

  auto e = std::make_shared<LearnOptions>();
  CLI::App* evolve = command(
      &app, "evolve", "Online Evolution of the prior with the optimizer as judge", e, runEvolve);
  addSessionOptions(evolve, &e->files, kPlannerFiles | kSimFile);
  evolve->add_option("--evolution", e->evolution, "Evolution settings (YAML)");
  evolve->add_option("--from", e->from, "Starting prior (the Offline model)")->required();
  evolve->add_option("--selected", e->selected,
                     "Selected optimizer inputs to collect (default: the config's)");
  evolve->add_option("--out", e->out, "Output model (safetensors)")->required();
  evolve->add_option("--checkpoint", e->checkpoint,
                     "Checkpoint directory (default: OUT.checkpoint); resumed if present");
  evolve->add_option("--jobs", e->jobs, "Threads (default: all cores)");
  evolve->add_flag("--restart", e->restart,
                   "Discard an existing checkpoint and start over (a checkpoint of other inputs "
                   "is refused otherwise)");
  addChoice(evolve, "--gate", &e->gate,
            "Execution feedback (Q3): 'execution' flies the retained candidates in order of J and "
            "keeps the first that completes (GSD, EGJE)");
  evolve->add_flag("--recovery-only", e->recovery_only,
                   "With --gate execution: targets only for conditions whose passing nominal "
                   "fails, from a successful alternative (RIR)");
}

}  // namespace talon::cli
