// The Execution-Aware Critic's commands: `talon dataset critic`, `talon train critic` and the
// evaluations that plan with the critic and fly the results (eval select, grasp-cost, feedback).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"
#include "talon/experiments/critic_labels.h"
#include "talon/train/critic_trainer.h"
#include "talon/train/mpi.h"

namespace talon::cli {

namespace {

std::string modelPath(const std::string& name) {
  return dataPath("models/" + name);
}

struct LabelOptions {
  deploy::SessionFiles files;
  experiments::LabelJob job;
  std::string offline = modelPath("prior-offline.safetensors");
  std::string scale, out;
  int scenes = -1;  // -1: not given
  int jobs = 0;
  bool restart = false, merge_only = false;
  LabelOptions() { job.seed = 300; }
};

void runLabels(const LabelOptions& o) {
  if (!o.scale.empty() && o.scenes != -1) throw InputError("give --scale or --scenes, not both");
  checkOutputs({o.out});
  const deploy::Session session(o.files);
  experiments::LabelJob job = o.job;
  job.scenes =
      o.scenes > 0 ? o.scenes : experiments::labelScale(o.scale.empty() ? "small" : o.scale).scenes;
  job.offline_prior = o.offline;
  if (job.parts.empty()) job.parts = o.out + ".parts";
  job.threads = threadCount(o.jobs);
  const learn::Partition partition = learn::processPartition();
  critic::LabelDataset out = experiments::runLabelCollection(
      session, job, partition, o.restart, o.merge_only,
      [](const std::string& text) { std::cerr << text << "\n"; },
      progressBars(fmt::format("labels ({} candidates per scene):",
                               experiments::candidatesPerScene(session))));
  if (partition.rank != 0) return;  // the lead rank writes
  out.attributes["command"] = fmt::format("talon dataset critic --scenes {} --seed {} --out {}",
                                          job.scenes, job.seed, o.out);
  out.save(o.out);
  std::cout << experiments::labelSummary(out) << " -> " << o.out << "\n";
}

struct CriticTrainOptions {
  std::string data, out, report;
  std::string critic_file = critic::defaultCriticPath();
  std::string deploy_file = deploy::defaultDeployPath();
  std::uint64_t seed = 0;
  bool seed_given = false;
  int epochs = 0;
};

void runTrainCritic(const CriticTrainOptions& o) {
  const std::string report = o.report.empty() ? o.out + ".quality.json" : o.report;
  const std::string stem = report.substr(0, report.rfind('.'));
  checkOutputs({o.out, report, stem + ".png"}, true);
  refuseOverwritingInputs(o.out, {o.data, o.critic_file});
  critic::CriticSettings settings = critic::loadCriticSettings(o.critic_file);
  if (o.seed_given) settings.train.seed = o.seed;
  if (o.epochs > 0) settings.train.max_epochs = o.epochs;
  const int max_calls = deploy::loadDeploySettings(o.deploy_file).max_calls;
  Progress progress("train critic: member epochs (stop early)");
  critic::CriticTraining t = critic::trainCriticOnLabels(critic::LabelDataset::load(o.data), o.data,
                                                         settings, max_calls, progress);
  t.critic.metadata()["command"] =
      fmt::format("talon train critic --data {} --out {}", o.data, o.out);
  t.critic.save(o.out);
  t.report["model"] = o.out;
  writeOutput(report, t.report.dump(1) + "\n");
  runPlotter("plot_critic_quality.py", {report, stem + ".png"});
  std::cout << critic::trainingLine(t) << " -> " << o.out << ", " << report << "\n";
}

// The evaluations that plan with the Online prior and the critic and fly the results.
struct CriticEvalOptions {
  deploy::SessionFiles files;
  experiments::EvalRequest request;
  experiments::FeedbackPriors priors{modelPath("prior-gsd.safetensors"),
                                     modelPath("prior-rir.safetensors"),
                                     modelPath("prior-egje.safetensors")};
  std::string out;
  int jobs = 0;
};

using Study = experiments::Evaluation (*)(const deploy::Session&, const CriticEvalOptions&,
                                          const experiments::EvalRequest&);

void addCriticEval(CLI::App* eval, const std::string& name, const std::string& doc,
                   std::uint64_t seed, const std::string& out, const std::string& seed_doc,
                   Study study, const std::function<void(CLI::App*, CriticEvalOptions*)>& extra) {
  auto o = std::make_shared<CriticEvalOptions>();
  o->request.seed = seed;
  o->out = out;
  CLI::App* c = eval->add_subcommand(name, doc);
  addSessionOptions(c, &o->files);
  addRequestOptions(c, &o->request, &o->jobs, seed_doc);
  c->add_option("--out", o->out, "Output JSON (a .md table and a .png beside it)");
  if (extra) extra(c, o.get());
  c->callback([o, study, name] {
    std::vector<std::string> inputs = o->files.all();
    inputs.insert(inputs.end(), {o->priors.gsd, o->priors.rir, o->priors.egje});
    checkEvaluationOutput(o->out, inputs);
    const deploy::Session session(o->files);
    experiments::Evaluation e = study(session, *o, withRun(o->request, o->jobs, "eval " + name));
    e.json["command"] = invocation();
    writeEvaluation(o->out, e);
  });
}

}  // namespace

void registerCriticCommands(CLI::App& app) {
  CLI::App* dataset = app.get_subcommand("dataset");
  auto l = std::make_shared<LabelOptions>();
  CLI::App* labels = dataset->add_subcommand(
      "critic",
      "Critic labels: per scene the heuristic, Offline, Online, deploy-perturbed and Gaussian "
      "candidates, optimized, featurized and flown (HDF5; resumable, MPI-sharded)");
  addSessionOptions(labels, &l->files);
  labels->add_option("--offline", l->offline, "Offline prior");
  labels->add_option("--scale", l->scale, "small (3,000 scenes, < 1 h here) or paper (28,454)");
  labels->add_option("--scenes", l->scenes, "Number of scenes (instead of --scale)")
      ->check(CLI::Range(1, 100000000));
  labels->add_option("--seed", l->job.seed, "Condition seed (disjoint from the evaluation's 900)");
  labels->add_option("--out", l->out, "Output HDF5 file")->required();
  labels->add_option("--parts", l->job.parts,
                     "Folder of the finished chunks (default: OUT.parts); a run resumes from it");
  labels->add_option("--jobs", l->jobs, "Threads per process (default: all cores)");
  labels->add_flag("--restart", l->restart, "Discard finished chunks and start over");
  labels->add_flag("--merge-only", l->merge_only,
                   "Only join the finished chunks (after ranks ran as separate jobs)");
  labels->callback([l] { runLabels(*l); });

  auto t = std::make_shared<CriticTrainOptions>();
  CLI::App* train = app.get_subcommand("train")->add_subcommand(
      "critic",
      "Train the Execution-Aware Critic ensemble on a label file; calibrate tau_EAC; report the "
      "held-out quality (LibTorch)");
  train->add_option("--data", t->data, "Labels (talon dataset critic)")->required();
  train->add_option("--out", t->out, "Output model (safetensors)")->required();
  train->add_option("--critic-config", t->critic_file, "Critic settings (YAML)");
  train->add_option("--deploy-config", t->deploy_file, "Deployment rule (YAML): its calls");
  train->add_option("--report", t->report,
                    "Quality report JSON (default: OUT.quality.json; a .png beside it)");
  train->add_option("--seed", t->seed, "Seed (default: the config's)")
      ->each([t](const std::string&) { t->seed_given = true; });
  train->add_option("--epochs", t->epochs, "Epoch limit (default: the config's)")
      ->check(CLI::Range(1, 100000));
  train->callback([t] { runTrainCritic(*t); });

  CLI::App* eval = app.get_subcommand("eval");
  addCriticEval(
      eval, "select",
      "Q2: Online mean, Cost-first K4, EAC fixed K4, EAC deployed and Oracle K4 on the same "
      "flown candidates; the Q1 EAC column",
      900, "out/q2/eval_select.json", "Condition seed (disjoint from the labels')",
      [](const deploy::Session& s, const CriticEvalOptions&, const experiments::EvalRequest& r) {
        return experiments::evalSelect(s, r);
      },
      {});
  addCriticEval(
      eval, "grasp-cost",
      "Q5: the prescribed PVO grasping cost vs the frozen critic's energy as the cost, from the "
      "same Online initializations, flown; recoveries, harms and feature contributions",
      1100, "out/q5/eval_grasp_cost.json", "Condition seed (disjoint from the labels' and Q1/Q2's)",
      [](const deploy::Session& s, const CriticEvalOptions&, const experiments::EvalRequest& r) {
        return experiments::evalGraspCost(s, r);
      },
      {});
  addCriticEval(
      eval, "feedback",
      "Q3: execution feedback in the prior (GSD, RIR, EGJE; one call each) vs after optimization "
      "(EAC deployed), paired against Online on the same flown scenes",
      900, "out/q3/eval_feedback.json", "Condition seed (Q1 and Q2 use 900: the same scenes)",
      [](const deploy::Session& s, const CriticEvalOptions& o, const experiments::EvalRequest& r) {
        return experiments::evalFeedback(s, r, o.priors);
      },
      [](CLI::App* c, CriticEvalOptions* o) {
        c->add_option("--gsd", o->priors.gsd, "GSD prior (talon evolve --gate execution)");
        c->add_option("--rir", o->priors.rir,
                      "RIR prior (talon evolve --gate execution --recovery-only)");
        c->add_option("--egje", o->priors.egje,
                      "EGJE prior (talon evolve --gate execution from Offline)");
      });
}

}  // namespace talon::cli
