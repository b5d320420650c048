#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/experiments/feedback.h"
#include "talon/train/evolution.h"
#include "talon/train/mpi.h"
#include "talon/train/offline.h"
#include "talon/train/trainer.h"

namespace talon::cli {

namespace {

struct DatasetOptions {
  deploy::SessionFiles files;
  int conditions = 5000;
  std::uint64_t seed = 100;
  std::string out;
  int jobs = 0;
};

void runDataset(const DatasetOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  const planner::Pipeline& pipeline = session.pipeline();
  learn::OfflineDatasetStats stats;
  learn::TrajectoryDataset d = learn::generateOfflineDataset(
      pipeline, o.conditions, o.seed, threadCount(o.jobs), &stats, Progress("dataset"));
  d.attributes["command"] = fmt::format("talon dataset offline --conditions {} --seed {} --out {}",
                                        o.conditions, o.seed, o.out);
  d.save(o.out);
  std::cout << fmt::format("{} of {} conditions kept (J <= tau_J {}), data hash {} -> {}\n",
                           stats.kept, o.conditions, pipeline.optimizer().calibration.tau_J,
                           d.hash(), o.out);
}

struct TrainOptions {
  std::string data, out;
  learn::PriorTrainSettings settings;
};

void runTrain(const TrainOptions& o) {
  learn::checkTrainSettings(o.settings);
  checkOutputs({o.out});
  refuseOverwritingInputs(o.out, {o.data});
  const learn::TrajectoryDataset d = learn::TrajectoryDataset::load(o.data);
  if (d.size() < 10)
    throw InputError(o.data + ": needs at least 10 rows, has " + std::to_string(d.size()));
  learn::PriorTrainReport report;
  learn::TrajectoryPrior prior = learn::trainPrior(d.c, d.u_star, o.settings, &report,
                                                   Progress("train: epochs (stops early)"));
  prior.metadata() = learn::offlineMetadata(d, o.data, o.settings, report);
  prior.metadata()["command"] =
      fmt::format("talon train prior --data {} --out {} --seed {}", o.data, o.out, o.settings.seed);
  prior.save(o.out);
  std::cout << fmt::format(
      "{} rows, {} epochs (best {}), train MSE {:.4f}, validation MSE {:.4f} -> {}\n", d.size(),
      report.epochs, report.best_epoch, report.train_loss, report.validation_loss, o.out);
}

struct EvolveOptions {
  deploy::SessionFiles files;
  std::string evolution = learn::defaultEvolutionPath();
  std::string from, out, checkpoint;
  int selected = 0;
  int jobs = 0;
  bool restart = false, recovery_only = false;
  std::string gate = "none";  // none | execution
};

void runEvolve(const EvolveOptions& o) {
  if (o.selected < 0) throw InputError("--selected must be >= 1 (or absent: the config's)");
  if (o.gate == "none" && o.recovery_only)
    throw InputError("--recovery-only needs --gate execution");
  checkOutputs({o.out});
  refuseOverwritingInputs(o.out, {o.from, o.evolution, o.files.sim});
  const deploy::Session session(o.files);
  learn::EvolutionSettings s = learn::loadEvolutionSettings(o.evolution);
  if (o.selected > 0) s.selected_target = o.selected;
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(o.from);
  const learn::Partition partition = learn::processPartition();
  const bool lead = partition.rank == 0;  // only rank 0 reports and writes
  const learn::ExecutionGate gate = o.gate == "execution"
                                        ? experiments::executionGate(session, o.recovery_only)
                                        : learn::ExecutionGate{};
  std::vector<learn::RoundStats> history;
  Progress progress("evolve: selected inputs");
  learn::TrajectoryPrior online = learn::evolve(
      offline, session.pipeline(), s, threadCount(o.jobs),
      o.checkpoint.empty() ? o.out + ".checkpoint" : o.checkpoint, &history,
      [&](const learn::RoundStats& r) {
        if (lead)
          progress(std::min(r.total_selected, s.selected_target), s.selected_target,
                   learn::roundLine(r, gate));
      },
      partition, o.restart, gate);
  if (!lead) return;
  learn::markOnline(&online, offline, o.from, s, history, partition.size, gate, o.evolution);
  online.metadata()["command"] = fmt::format(
      "talon evolve --from {} --selected {}{}{} --out {}", o.from, s.selected_target,
      o.evolution == learn::defaultEvolutionPath() ? "" : " --evolution " + o.evolution,
      gate.active() ? (o.recovery_only ? " --gate execution --recovery-only" : " --gate execution")
                    : "",
      o.out);
  online.save(o.out);
  std::cout << fmt::format("{} rounds, {} selected inputs -> {}\n", history.size(),
                           history.empty() ? 0 : history.back().total_selected, o.out);
}

struct EvalOptions {
  deploy::SessionFiles files;
  experiments::EvalRequest request{1000, 900};
  std::string methods = "heuristic,offline,online";
  std::string offline = learn::defaultOfflinePriorPath();
  std::string out = "out/eval_init.json";
  int jobs = 0;
  bool fly = false;
};

void runEval(const EvalOptions& o) {
  checkEvaluationOutput(o.out, {o.offline, o.files.prior, o.files.sim});
  const deploy::Session session(o.files);
  writeEvaluation(o.out, experiments::evalInit(session, withRun(o.request, o.jobs, "eval"),
                                               splitList(o.methods), o.offline, o.fly));
}

struct ConsistencyOptions {
  deploy::SessionFiles files;
  std::string methods = "heuristic,offline,online";
  std::string offline = learn::defaultOfflinePriorPath();
  experiments::ConsistencyOptions study;
  std::string out = "out/q4/eval_consistency.json";
  int jobs = 0;
};

void runConsistency(ConsistencyOptions o) {
  checkEvaluationOutput(o.out, {o.offline, o.files.prior});
  const deploy::Session session(o.files);
  o.study.threads = threadCount(o.jobs);
  experiments::Evaluation e = experiments::evalConsistency(
      session, splitList(o.methods), o.offline, o.study, progressBars("eval consistency"));
  e.json["command"] = invocation();
  writeEvaluation(o.out, e);
}

}  // namespace

void registerLearnCommands(CLI::App& app) {
  auto d = std::make_shared<DatasetOptions>();
  CLI::App* dataset = app.add_subcommand("dataset", "Datasets of optimized trajectories");
  dataset->require_subcommand(1);
  CLI::App* off = dataset->add_subcommand(
      "offline", "Heuristic -> optimizer on N conditions; keep J <= tau_J (HDF5)");
  addSessionOptions(off, &d->files, kPlannerFiles);
  off->add_option("--conditions", d->conditions, "Number of conditions");
  off->add_option("--seed", d->seed, "Condition seed");
  off->add_option("--out", d->out, "Output HDF5 file")->required();
  off->add_option("--jobs", d->jobs, "Threads (default: all cores)");
  off->callback([d] { runDataset(*d); });

  auto t = std::make_shared<TrainOptions>();
  CLI::App* train = app.add_subcommand("train", "Train learned components");
  train->require_subcommand(1);
  CLI::App* prior = train->add_subcommand(
      "prior", "Offline Supervised Learning of the trajectory prior (LibTorch)");
  prior->add_option("--data", t->data, "Dataset (talon dataset offline)")->required();
  prior->add_option("--out", t->out, "Output model (safetensors)")->required();
  prior->add_option("--seed", t->settings.seed, "Seed");
  prior->add_option("--epochs", t->settings.max_epochs, "Epoch limit");
  prior->add_option("--patience", t->settings.patience, "Early-stopping patience");
  prior->callback([t] { runTrain(*t); });

  auto e = std::make_shared<EvolveOptions>();
  CLI::App* evolve =
      app.add_subcommand("evolve", "Online Evolution of the prior with the optimizer as judge");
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
  evolve
      ->add_option("--gate", e->gate,
                   "Execution feedback (Q3): 'execution' flies the retained candidates in order "
                   "of J and keeps the first that completes (GSD, EGJE)")
      ->check(CLI::IsMember({"none", "execution"}));
  evolve->add_flag("--recovery-only", e->recovery_only,
                   "With --gate execution: targets only for conditions whose passing nominal "
                   "fails, from a successful alternative (RIR)");
  evolve->callback([e] { runEvolve(*e); });

  auto v = std::make_shared<EvalOptions>();
  CLI::App* eval = app.add_subcommand("eval", "Evaluations");
  eval->require_subcommand(1);
  CLI::App* ei = eval->add_subcommand("init", "Compare initializers on the same fresh conditions");
  addSessionOptions(ei, &v->files, kPlannerFiles | kPriorFile | kSimFile);
  addRequestOptions(ei, &v->request, &v->jobs, "Condition seed (disjoint from training)");
  ei->add_option("--methods", v->methods, "Comma-separated: heuristic, offline, online");
  ei->add_option("--offline", v->offline, "Offline prior");
  ei->add_option("--out", v->out, "Output JSON (a .md table and a .png beside it)");
  ei->add_flag("--fly", v->fly, "Also fly every plan in the simulator (contact, lift, complete)");
  ei->callback([v] { runEval(*v); });

  auto q = std::make_shared<ConsistencyOptions>();
  CLI::App* ec = eval->add_subcommand(
      "consistency",
      "Q4: sensitivity to initialization perturbations, spread under nearby conditions, and the "
      "constant vs quadratic model of the aligned end-effector paths (no simulator)");
  addSessionOptions(ec, &q->files, kPlannerFiles | kPriorFile);
  ec->add_option("--methods", q->methods, "Comma-separated: heuristic, offline, online");
  ec->add_option("--offline", q->offline, "Offline prior");
  ec->add_option("--sensitivity-conditions", q->study.sensitivity_conditions,
                 "Conditions of the perturbation study (averaged)")
      ->check(CLI::Range(1, 100000));
  ec->add_option("--nearby", q->study.nearby_samples, "Conditions near the base one")
      ->check(CLI::Range(2, 100000));
  ec->add_option("--development", q->study.development,
                 "Conditions the constant and quadratic models are fitted on")
      ->check(CLI::Range(30, 1000000));
  ec->add_option("--evaluation", q->study.evaluation, "Fresh conditions they are evaluated on")
      ->check(CLI::Range(1, 1000000));
  ec->add_option("--seed", q->study.seed, "Condition seed (evaluation: seed + 1)");
  ec->add_option("--out", q->out, "Output JSON (a .md table and a .png beside it)");
  ec->add_option("--jobs", q->jobs, "Threads (default: all cores)");
  ec->callback([q] { runConsistency(*q); });
}

}  // namespace talon::cli
