#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "mpi_partition.h"
#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/experiments/consistency.h"
#include "talon/experiments/execution.h"
#include "talon/experiments/init_comparison.h"
#include "talon/learn/dataset.h"
#include "talon/learn/prior.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/settings.h"
#include "talon/sim/simulator.h"
#include "talon/train/evolution.h"
#include "talon/train/offline.h"
#include "talon/train/trainer.h"

namespace talon::cli {

namespace {

// ---------------------------------------------------------------- dataset offline
struct DatasetOptions {
  planner::PlannerFiles files;
  int conditions = 5000;
  std::uint64_t seed = 100;
  std::string out;
  int jobs = 0;
};

void runDataset(const DatasetOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  checkOutputs({o.out});
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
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

// ---------------------------------------------------------------- train prior
struct TrainOptions {
  std::string data, out;
  learn::PriorTrainSettings settings;
};

void runTrain(const TrainOptions& o) {
  learn::checkTrainSettings(o.settings);
  checkOutputs({o.out});
  const learn::TrajectoryDataset d = learn::TrajectoryDataset::load(o.data);
  if (d.size() < 10)
    throw InputError(o.data + ": needs at least 10 rows, has " + std::to_string(d.size()));
  learn::PriorTrainReport report;
  Progress progress("train: epochs (stops early)");
  learn::TrajectoryPrior prior = learn::trainPrior(d.c, d.u_star, o.settings, &report, progress);
  prior.metadata() = learn::offlineMetadata(d, o.data, o.settings, report);
  prior.metadata()["command"] =
      fmt::format("talon train prior --data {} --out {} --seed {}", o.data, o.out, o.settings.seed);
  prior.save(o.out);
  std::cout << fmt::format(
      "{} rows, {} epochs (best {}), train MSE {:.4f}, validation MSE {:.4f} -> {}\n", d.size(),
      report.epochs, report.best_epoch, report.train_loss, report.validation_loss, o.out);
}

// ---------------------------------------------------------------- evolve
struct EvolveOptions {
  planner::PlannerFiles files;
  std::string evolution = learn::defaultEvolutionPath();
  std::string from, out, checkpoint;
  int selected = 0;
  int jobs = 0;
  bool restart = false;
  std::string gate = "none";  // none | execution
  bool recovery_only = false;
  std::string sim_file = sim::defaultSimPath();
};

// The execution gate of the Q3 designs: the optimized trajectory is flown (scene seed from the
// candidate's stream, disjoint from the evaluation scenes 0..N) and must complete.
learn::ExecutionGate executionGate(const EvolveOptions& o, const planner::Pipeline& pipeline,
                                   std::shared_ptr<const sim::Simulator>* simulator) {
  learn::ExecutionGate gate;
  if (o.gate == "none") {
    if (o.recovery_only) throw InputError("--recovery-only needs --gate execution");
    return gate;
  }
  *simulator = std::make_shared<const sim::Simulator>(pipeline.robot(), pipeline.scene(),
                                                      sim::loadSimSettings(o.sim_file));
  // The checkpoint of a gated run depends on how candidates are flown: the simulator settings
  // and the scene file enter its fingerprint with the gate's name.
  Checksum flown;
  flown.add(readFile(o.sim_file));
  flown.add(readFile(o.files.scene));
  gate.name = "execution " + flown.hex();
  gate.recovery_only = o.recovery_only;
  const sim::Simulator* sim = simulator->get();
  gate.accept = [&pipeline, sim](const scene::Condition& c, const VecX& z, std::uint64_t stream) {
    return experiments::flyDecided(*sim, pipeline, c, z, (0x5EEDull << 40) | stream).complete;
  };
  return gate;
}

void runEvolve(const EvolveOptions& o) {
  if (o.selected < 0) throw InputError("--selected must be >= 1 (or absent: the config's)");
  checkOutputs({o.out});
  refuseOverwritingInputs(o.out, {o.from, o.evolution, o.sim_file});
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  learn::EvolutionSettings s = learn::loadEvolutionSettings(o.evolution);
  if (o.selected > 0) s.selected_target = o.selected;
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(o.from);
  const std::string checkpoint = o.checkpoint.empty() ? o.out + ".checkpoint" : o.checkpoint;
  const learn::Partition partition = processPartition();
  const bool lead = partition.rank == 0;  // only rank 0 reports and writes
  std::shared_ptr<const sim::Simulator> simulator;
  const learn::ExecutionGate gate = executionGate(o, pipeline, &simulator);
  std::vector<learn::RoundStats> history;
  Progress progress("evolve: selected inputs");
  learn::TrajectoryPrior online = learn::evolve(
      offline, pipeline, s, threadCount(o.jobs), checkpoint, &history,
      [&](const learn::RoundStats& r) {
        if (lead)
          progress(std::min(r.total_selected, s.selected_target), s.selected_target,
                   fmt::format("round {}: K {} sigma {:.2f}, nominal J {:.1f} pass {:.0f} % "
                               "iterations {:.0f}",
                               r.round, r.candidates, r.sigma, r.nominal_mean_objective,
                               100 * r.nominal_pass_rate, r.nominal_mean_iterations) +
                       (gate.active() ? fmt::format(", {} flights", r.gate_calls) : ""));
      },
      partition, o.restart, gate);
  if (!lead) return;
  learn::markOnline(&online, offline, o.from, s, history, partition.size);
  if (gate.active()) {
    online.metadata()["execution_gate"] =
        gate.recovery_only ? "execution, recovery only" : "execution";
    online.metadata()["evolution_file"] = o.evolution;
  }
  online.metadata()["command"] = fmt::format(
      "talon evolve --from {} --selected {}{}{} --out {}", o.from, s.selected_target,
      o.evolution == learn::defaultEvolutionPath() ? "" : " --evolution " + o.evolution,
      gate.active()
          ? (gate.recovery_only ? " --gate execution --recovery-only" : " --gate execution")
          : "",
      o.out);
  online.save(o.out);
  std::cout << fmt::format("{} rounds, {} selected inputs -> {}\n", history.size(),
                           history.empty() ? 0 : history.back().total_selected, o.out);
}

// ---------------------------------------------------------------- eval init
struct EvalOptions {
  planner::PlannerFiles files;
  std::string methods = "heuristic,offline,online";
  std::string offline = learn::defaultOfflinePriorPath();
  std::string online = learn::defaultOnlinePriorPath();
  int conditions = 1000;
  std::uint64_t seed = 900;
  std::string out = "out/eval_init.json";
  int jobs = 0;
  bool fly = false;
  std::string sim_file = sim::defaultSimPath();
};

void runEval(const EvalOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  const std::string stem = jsonOutputStem(o.out, {o.offline, o.online, o.sim_file});
  checkOutputs({o.out, stem + ".md", stem + ".png"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const auto owned =
      experiments::namedInitializers(pipeline, splitList(o.methods), o.offline, o.online);
  const auto inits = experiments::initializerViews(owned);
  std::unique_ptr<sim::Simulator> simulator;
  if (o.fly)
    simulator = std::make_unique<sim::Simulator>(pipeline.robot(), pipeline.scene(),
                                                 sim::loadSimSettings(o.sim_file));
  std::map<std::string, Progress> bars;
  const experiments::InitComparison c = experiments::compareInitializers(
      pipeline, inits, o.seed, o.conditions, threadCount(o.jobs),
      [&](const std::string& m, int d, int n) {
        bars.try_emplace(m, "eval " + m).first->second(d, n);
      },
      simulator.get());
  const std::string md = experiments::comparisonMarkdown(c);
  writeEvaluation(o.out,
                  experiments::comparisonJson(c, o.seed, pipeline.optimizer().calibration.tau_J),
                  md, "plot_eval_init.py");
}

// ---------------------------------------------------------------- eval consistency
struct ConsistencyCommandOptions {
  planner::PlannerFiles files;
  std::string methods = "heuristic,offline,online";
  std::string offline = learn::defaultOfflinePriorPath();
  std::string online = learn::defaultOnlinePriorPath();
  experiments::ConsistencyOptions study;
  std::string out = "out/q4/eval_consistency.json";
  int jobs = 0;
};

void runConsistencyCommand(ConsistencyCommandOptions o) {
  const std::string stem = jsonOutputStem(o.out, {o.offline, o.online});
  checkOutputs({o.out, stem + ".md", stem + ".png"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const auto owned =
      experiments::namedInitializers(pipeline, splitList(o.methods), o.offline, o.online);
  const auto inits = experiments::initializerViews(owned);
  o.study.threads = threadCount(o.jobs);
  std::map<std::string, Progress> bars;
  nlohmann::ordered_json j = experiments::runConsistency(
      pipeline, inits, o.study, [&](const std::string& stage, int d, int n) {
        bars.try_emplace(stage, "eval consistency " + stage).first->second(d, n);
      });
  j["command"] = invocation();
  writeEvaluation(o.out, j, experiments::consistencyMarkdown(j), "plot_eval_consistency.py");
}

}  // namespace

void registerLearnCommands(CLI::App& app) {
  auto d = std::make_shared<DatasetOptions>();
  CLI::App* dataset = app.add_subcommand("dataset", "Datasets of optimized trajectories");
  dataset->require_subcommand(1);
  CLI::App* off = dataset->add_subcommand(
      "offline", "Heuristic -> optimizer on N conditions; keep J <= tau_J (HDF5)");
  addPlannerOptions(off, &d->files);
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
  addPlannerOptions(evolve, &e->files);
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
  evolve->add_option("--sim", e->sim_file, "Simulator settings for --gate (YAML)");
  evolve->callback([e] { runEvolve(*e); });

  auto v = std::make_shared<EvalOptions>();
  CLI::App* eval = app.add_subcommand("eval", "Evaluations");
  eval->require_subcommand(1);
  CLI::App* ei = eval->add_subcommand("init", "Compare initializers on the same fresh conditions");
  addPlannerOptions(ei, &v->files);
  ei->add_option("--methods", v->methods, "Comma-separated: heuristic, offline, online");
  ei->add_option("--offline", v->offline, "Offline prior");
  ei->add_option("--online", v->online, "Online prior");
  ei->add_option("--conditions", v->conditions, "Number of conditions");
  ei->add_option("--seed", v->seed, "Condition seed (disjoint from training)");
  ei->add_option("--out", v->out, "Output JSON (a .md table and a .png beside it)");
  ei->add_option("--jobs", v->jobs, "Threads (default: all cores)");
  ei->add_flag("--fly", v->fly, "Also fly every plan in the simulator (contact, lift, complete)");
  ei->add_option("--sim", v->sim_file, "Simulator settings for --fly (YAML)");
  ei->callback([v] { runEval(*v); });

  auto q = std::make_shared<ConsistencyCommandOptions>();
  CLI::App* ec = eval->add_subcommand(
      "consistency",
      "Q4: sensitivity to initialization perturbations, spread under nearby conditions, and the "
      "constant vs quadratic model of the aligned end-effector paths (no simulator)");
  addPlannerOptions(ec, &q->files);
  ec->add_option("--methods", q->methods, "Comma-separated: heuristic, offline, online");
  ec->add_option("--offline", q->offline, "Offline prior");
  ec->add_option("--online", q->online, "Online prior");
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
  ec->callback([q] { runConsistencyCommand(*q); });
}

}  // namespace talon::cli
