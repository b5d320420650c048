// `talon dataset critic`: label collection for the Execution-Aware Critic (more critic
// commands are registered here as they arrive).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "mpi_partition.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"
#include "talon/critic/critic.h"
#include "talon/critic/evaluation.h"
#include "talon/critic/grasp_cost.h"
#include "talon/critic/settings.h"
#include "talon/deploy/deployed_planner.h"
#include "talon/experiments/critic_labels.h"
#include "talon/experiments/feedback.h"
#include "talon/experiments/grasp_cost.h"
#include "talon/experiments/selection.h"
#include "talon/sim/settings.h"
#include "talon/train/critic_trainer.h"

namespace talon::cli {

namespace {

std::string modelPath(const std::string& name) {
  return dataPath("models/" + name);
}

// ---------------------------------------------------------------- dataset critic
struct LabelOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string critic_file = critic::defaultCriticPath();
  std::string offline = modelPath("prior-offline.safetensors");
  std::string online = modelPath("prior-online.safetensors");
  std::string scale;
  int scenes = -1;  // -1: not given
  std::uint64_t seed = 300;
  std::string out, parts;
  int jobs = 0;
  bool restart = false, merge_only = false;
};

void runLabels(const LabelOptions& o) {
  if (!o.scale.empty() && o.scenes != -1) throw InputError("give --scale or --scenes, not both");
  checkOutputs({o.out});
  experiments::LabelJob job;
  job.scenes =
      o.scenes > 0 ? o.scenes : experiments::labelScale(o.scale.empty() ? "small" : o.scale).scenes;
  job.seed = o.seed;
  job.offline_prior = o.offline;
  job.online_prior = o.online;
  job.settings = critic::loadCriticSettings(o.critic_file);
  job.parts = o.parts.empty() ? o.out + ".parts" : o.parts;
  job.threads = threadCount(o.jobs);
  const learn::Partition partition = processPartition();
  job.rank = partition.rank;
  job.ranks = partition.size;
  const bool lead = partition.rank == 0;
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  if (o.restart && lead && std::filesystem::exists(job.parts))
    for (const auto& entry : std::filesystem::directory_iterator(job.parts))
      if (entry.path().filename().string().rfind("chunk-", 0) == 0)
        std::filesystem::remove(entry.path());
  if (partition.size > 1) {  // nobody starts before rank 0 has cleared the folder
    std::vector<double> barrier{0.0};
    partition.share(&barrier);
  }
  if (!o.merge_only) {
    const int per_scene = experiments::candidatesPerScene(job.settings);
    Progress progress(fmt::format("labels ({} candidates per scene, rank {} of {}): scenes",
                                  per_scene, partition.rank, partition.size));
    const int computed = experiments::collectLabels(
        pipeline, simulator, job, [&](int done, int total) { progress(done, total); });
    if (lead || partition.size > 1)
      std::cerr << fmt::format(
          "rank {}: {} chunk(s) collected now (chunks finished earlier kept)\n", partition.rank,
          computed);
    if (partition.size > 1) {  // the merge waits for every rank's chunks
      std::vector<double> barrier{0.0};
      partition.share(&barrier);
    }
  }
  if (!lead) return;
  experiments::LabelDataset d = experiments::mergeLabels(pipeline, simulator, job);
  d.attributes["command"] = fmt::format("talon dataset critic --scenes {} --seed {} --out {}",
                                        job.scenes, job.seed, o.out);
  d.save(o.out);
  int flown = 0, complete = 0, passed = 0;
  for (int i = 0; i < d.size(); ++i) {
    flown += d.failure(i) >= 0;
    complete += d.labels(i, 2) > 0.5;
    passed += d.passed(i) > 0.5;
  }
  std::cout << fmt::format(
      "{} scenes, {} candidates: {} passed, {} flown, {} complete ({:.1f} % of flown); data hash "
      "{} -> {}\n",
      job.scenes, d.size(), passed, flown, complete, flown > 0 ? 100.0 * complete / flown : 0.0,
      d.hash(), o.out);
}

// ---------------------------------------------------------------- train critic
struct CriticTrainOptions {
  std::string data, out;
  std::string critic_file = critic::defaultCriticPath();
  std::string report;
  std::uint64_t seed = 0;
  bool seed_given = false;
  int epochs = 0;
};

// Rows of @p d that were optimized and flown (the critic judges optimized trajectories).
std::vector<int> flownRows(const experiments::LabelDataset& d) {
  std::vector<int> rows;
  for (int i = 0; i < d.size(); ++i)
    if (d.planned(i) > 0.5 && d.failure(i) >= 0) rows.push_back(i);
  return rows;
}

template <class M>
M pick(const M& m, const std::vector<int>& rows) {
  M out(rows.size(), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(i) = m.row(rows[i]);
  return out;
}

// Held-out quality of @p c on rows @p rows of @p d: AUC and reliability of each head, the
// same-scene ranking accuracy of the score, as JSON.
nlohmann::ordered_json quality(const critic::Critic& c, const critic::ScoreSettings& score,
                               const experiments::LabelDataset& d, const std::vector<int>& rows) {
  const int n = static_cast<int>(rows.size());
  MatX mean(n, critic::kHeads);
  VecX s(n), scene(n);
  for (int i = 0; i < n; ++i) {
    const critic::CriticEvaluation e =
        c.evaluate(d.features.row(rows[i]).transpose(), score, false);
    mean.row(i) = e.mean.transpose();
    s[i] = e.score;
    scene[i] = d.scene(rows[i]);
  }
  const MatX y = pick(d.labels, rows);
  nlohmann::ordered_json heads = nlohmann::ordered_json::object();
  for (int h = 0; h < critic::kHeads; ++h) {
    const VecX p = mean.col(h).unaryExpr([](double l) { return 1.0 / (1.0 + std::exp(-l)); });
    const auto bins = critic::reliability(p, y.col(h), 10);
    nlohmann::ordered_json jb = nlohmann::ordered_json::array();
    for (const auto& b : bins)
      jb.push_back({{"lo", b.lo},
                    {"hi", b.hi},
                    {"count", b.count},
                    {"predicted", b.predicted},
                    {"observed", b.observed}});
    heads[critic::headName(h)] = {{"auc", critic::rocAuc(mean.col(h), y.col(h))},
                                  {"positive_rate", y.col(h).mean()},
                                  {"ece", critic::expectedCalibrationError(bins)},
                                  {"reliability", jb}};
  }
  const critic::PairRanking pr = critic::pairRanking(s, y.col(2), scene);
  return {{"rows", n},
          {"heads", heads},
          {"score_auc_complete", critic::rocAuc(s, y.col(2))},
          {"pairs", pr.pairs},
          {"pair_ranking_accuracy", pr.accuracy}};
}

// A JSON number, NaN for null (an AUC without both classes is written as null).
double number(const nlohmann::ordered_json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

void runTrainCritic(const CriticTrainOptions& o) {
  const std::string report = o.report.empty() ? o.out + ".quality.json" : o.report;
  const std::string stem = report.substr(0, report.rfind('.'));
  checkOutputs({o.out, report, stem + ".png"}, true);
  critic::CriticSettings settings = critic::loadCriticSettings(o.critic_file);
  if (o.seed_given) settings.train.seed = o.seed;
  if (o.epochs > 0) settings.train.max_epochs = o.epochs;
  const experiments::LabelDataset d = experiments::LabelDataset::load(o.data);
  const std::vector<int> rows = flownRows(d);
  if (rows.size() < 50)
    throw InputError(
        fmt::format("{}: {} flown candidates; the critic needs at least 50", o.data, rows.size()));
  const critic::TrainSettings& t = settings.train;
  VecX scene_all = d.scene.col(0);
  const critic::SceneSplit split =
      critic::splitByScene(pick(d.scene, rows).col(0), t.validation_fraction,
                           t.calibration_fraction, t.test_fraction, t.seed);
  auto global = [&](const std::vector<int>& local) {
    std::vector<int> g;
    for (int i : local)
      g.push_back(rows[i]);
    return g;
  };
  const std::vector<int> train = global(split.train), val = global(split.validation),
                         cal = global(split.calibration), test = global(split.test);
  std::vector<critic::CriticMemberReport> members;
  Progress progress("train critic: member epochs (stop early)");
  // The model records the feature times its features were computed with: the label file's.
  critic::FeatureSettings features;
  for (auto [key, field] : {std::pair<const char*, double*>{"pre_offset_s", &features.pre_offset_s},
                            {"post_offset_s", &features.post_offset_s}}) {
    const auto it = d.attributes.find(key);
    if (it == d.attributes.end())
      throw InputError(o.data + ": label file lacks the attribute " + key);
    *field = parseReal(it->second, o.data + ": attribute " + key);
  }
  critic::Critic c = critic::trainCritic(
      d.features, d.labels, scene_all, train, val, t, features, &members,
      [&](int m, int epoch, int max) { progress(m * max + epoch, t.models * max); });
  // tau_EAC on the calibration split: replay of the deployment rule.
  VecX cs(cal.size());
  for (std::size_t i = 0; i < cal.size(); ++i)
    cs[i] = c.evaluate(d.features.row(cal[i]).transpose(), settings.score, false).score;
  const VecX passed = pick(d.passed, cal).col(0), complete = pick(d.labels, cal).col(2),
             scene = pick(d.scene, cal).col(0), call = pick(MatX(d.deployCalls()), cal).col(0);
  const int calls = settings.deploy.max_calls;
  const critic::DeployReplay tau = critic::calibrateTau(cs, passed, complete, scene, call, calls);
  const critic::DeployReplay nominal =
      critic::replayDeployment(-1e300, cs, passed, complete, scene, call, calls);
  const nlohmann::ordered_json q = quality(c, settings.score, d, test);
  auto& meta = c.metadata();
  meta["tau_eac"] = fmt::format("{:.17g}", tau.tau);
  meta["tau_rule"] =
      "maximizes the complete rate of the deployment rule replayed on the calibration scenes; "
      "ties: the lowest";
  meta["calibration_complete_rate"] = fmt::format("{:.6f}", tau.complete_rate);
  meta["calibration_mean_calls"] = fmt::format("{:.4f}", tau.mean_calls);
  meta["data_file"] = o.data;
  meta["data_hash"] = d.hash();
  meta["seed"] = std::to_string(t.seed);
  meta["split_rows"] = fmt::format("train {}, validation {}, calibration {}, test {}", train.size(),
                                   val.size(), cal.size(), test.size());
  meta["test_auc_complete"] = fmt::format("{:.4f}", number(q["heads"]["complete"]["auc"]));
  meta["command"] = fmt::format("talon train critic --data {} --out {}", o.data, o.out);
  for (std::size_t m = 0; m < members.size(); ++m)
    meta[fmt::format("member{}_epochs", m)] =
        fmt::format("{} (best {}, validation loss {:.4f})", members[m].epochs,
                    members[m].best_epoch, members[m].validation_loss);
  c.save(o.out);
  nlohmann::ordered_json curves = nlohmann::ordered_json::array();
  for (const auto& m : members)
    curves.push_back({{"epochs", m.epochs},
                      {"best_epoch", m.best_epoch},
                      {"train", m.train_curve},
                      {"validation", m.validation_curve}});
  const nlohmann::ordered_json out = {{"model", o.out},
                                      {"data", o.data},
                                      {"data_hash", d.hash()},
                                      {"split",
                                       {{"train", train.size()},
                                        {"validation", val.size()},
                                        {"calibration", cal.size()},
                                        {"test", test.size()}}},
                                      {"tau_eac", tau.tau},
                                      {"calibration",
                                       {{"scenes", tau.scenes},
                                        {"complete_rate", tau.complete_rate},
                                        {"mean_calls", tau.mean_calls},
                                        {"unaccepted", tau.unaccepted},
                                        {"online_nominal_complete_rate", nominal.complete_rate}}},
                                      {"test", q},
                                      {"members", curves}};
  writeOutput(report, out.dump(1) + "\n");
  runPlotter("plot_critic_quality.py", {report, stem + ".png"});
  std::cout << fmt::format(
      "{} flown candidates ({} train / {} validation / {} calibration / {} test rows); test AUC "
      "contact {:.3f}, lift {:.3f}, complete {:.3f}; same-scene ranking {:.3f} over {} pairs; "
      "tau_EAC {:.4f} (calibration: {:.1f} % complete at {:.2f} calls vs {:.1f} % for the "
      "nominal) -> {}, {}\n",
      rows.size(), train.size(), val.size(), cal.size(), test.size(),
      number(q["heads"]["contact"]["auc"]), number(q["heads"]["lift"]["auc"]),
      number(q["heads"]["complete"]["auc"]), number(q["pair_ranking_accuracy"]),
      q["pairs"].get<long>(), tau.tau, 100 * tau.complete_rate, tau.mean_calls,
      100 * nominal.complete_rate, o.out, report);
}

// ---------------------------------------------------------------- eval select
// The options of the evaluations that plan with the Online prior and the critic and fly the
// results (eval select, grasp-cost, feedback).
struct CriticEvalOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string critic_file = critic::defaultCriticPath();
  std::string online = modelPath("prior-online.safetensors");
  std::string critic = critic::defaultCriticModelPath();
  int conditions = 2000;
  std::uint64_t seed = 900;
  std::string out;
  int jobs = 0;
};

void addCriticEvalOptions(CLI::App* app, CriticEvalOptions* o, const std::string& seed_doc) {
  addPlannerOptions(app, &o->files);
  app->add_option("--sim", o->sim_file, "Simulator settings (YAML)");
  app->add_option("--critic-config", o->critic_file, "Critic settings (YAML)");
  app->add_option("--online", o->online, "Online prior");
  app->add_option("--critic", o->critic, "Critic model");
  app->add_option("--conditions", o->conditions, "Number of scenes")->check(CLI::Range(1, 200000));
  app->add_option("--seed", o->seed, seed_doc);
  app->add_option("--out", o->out, "Output JSON (a .md table and a .png beside it)");
  app->add_option("--jobs", o->jobs, "Threads (default: all cores)");
}

struct SelectOptions : CriticEvalOptions {
  SelectOptions() { out = "out/q2/eval_select.json"; }
};

void runSelect(const SelectOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  const std::string stem = jsonOutputStem(o.out, {o.online, o.critic, o.critic_file, o.sim_file});
  checkOutputs({o.out, stem + ".md", stem + ".png"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const deploy::DeployedPlanner planner =
      deploy::DeployedPlanner::load(pipeline, o.online, o.critic, o.critic_file);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  Progress progress(
      fmt::format("eval select ({} candidates per scene, flown): scenes", planner.maxCalls()));
  const auto scenes = experiments::runSelection(pipeline, planner, simulator, o.conditions, o.seed,
                                                threadCount(o.jobs), progress);
  nlohmann::ordered_json j = experiments::selectionJson(scenes, o.seed, planner.tau());
  j["critic"] = o.critic;
  j["online"] = o.online;
  j["command"] = invocation();
  writeEvaluation(o.out, j, experiments::selectionMarkdown(j), "plot_eval_select.py");
}

// ---------------------------------------------------------------- eval grasp-cost
struct GraspCostOptions : CriticEvalOptions {
  GraspCostOptions() {
    seed = 1100;
    out = "out/q5/eval_grasp_cost.json";
  }
};

void runGraspCostEval(const GraspCostOptions& o) {
  const std::string stem = jsonOutputStem(o.out, {o.online, o.critic, o.critic_file, o.sim_file});
  checkOutputs({o.out, stem + ".md", stem + ".png"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const auto init = pipeline.prior(o.online, "online");
  const auto cost = critic::loadEacGraspCost(o.critic, o.critic_file, pipeline.layout(),
                                             pipeline.robot(), pipeline.scene());
  const critic::ScoreSettings score = critic::loadCriticSettings(o.critic_file).score;
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  Progress progress("eval grasp-cost (PVO and EAC cost from the Online prediction, flown): scenes");
  const auto scenes = experiments::runGraspCost(
      pipeline, *init, cost, score, simulator, o.conditions, o.seed, threadCount(o.jobs), progress);
  nlohmann::ordered_json j = experiments::graspCostJson(scenes, *cost, score, o.seed);
  j["critic"] = o.critic;
  j["online"] = o.online;
  j["command"] = invocation();
  writeEvaluation(o.out, j, experiments::graspCostMarkdown(j), "plot_eval_grasp_cost.py");
}

// ---------------------------------------------------------------- eval feedback
struct FeedbackOptions : CriticEvalOptions {
  std::string gsd = modelPath("prior-gsd.safetensors");
  std::string rir = modelPath("prior-rir.safetensors");
  std::string egje = modelPath("prior-egje.safetensors");
  FeedbackOptions() { out = "out/q3/eval_feedback.json"; }
};

void runFeedbackEval(const FeedbackOptions& o) {
  const std::string stem =
      jsonOutputStem(o.out, {o.online, o.gsd, o.rir, o.egje, o.critic, o.critic_file, o.sim_file});
  checkOutputs({o.out, stem + ".md", stem + ".png"}, true);
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  std::vector<std::unique_ptr<planner::PriorInitializer>> owned;
  std::vector<std::pair<std::string, const planner::Initializer*>> designs;
  for (const auto& [name, path] : std::vector<std::pair<std::string, std::string>>{
           {"online", o.online}, {"gsd", o.gsd}, {"rir", o.rir}, {"egje", o.egje}}) {
    owned.push_back(pipeline.prior(path, name));
    designs.emplace_back(name, owned.back().get());
  }
  const deploy::DeployedPlanner eac =
      deploy::DeployedPlanner::load(pipeline, o.online, o.critic, o.critic_file);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  Progress progress("eval feedback (Online, GSD, RIR, EGJE, EAC deployed; flown): scenes");
  const auto scenes = experiments::runFeedback(pipeline, designs, &eac, simulator, o.conditions,
                                               o.seed, threadCount(o.jobs), progress);
  nlohmann::ordered_json j = experiments::feedbackJson(scenes, o.seed);
  j["models"] = {
      {"online", o.online}, {"gsd", o.gsd}, {"rir", o.rir}, {"egje", o.egje}, {"critic", o.critic}};
  j["command"] = invocation();
  writeEvaluation(o.out, j, experiments::feedbackMarkdown(j), "plot_eval_feedback.py");
}

}  // namespace

void registerCriticCommands(CLI::App& app) {
  CLI::App* dataset = app.get_subcommand("dataset");
  auto l = std::make_shared<LabelOptions>();
  CLI::App* labels = dataset->add_subcommand(
      "critic",
      "Critic labels: per scene the heuristic, Offline, Online, deploy-perturbed and Gaussian "
      "candidates, optimized, featurized and flown (HDF5; resumable, MPI-sharded)");
  addPlannerOptions(labels, &l->files);
  labels->add_option("--sim", l->sim_file, "Simulator settings (YAML)");
  labels->add_option("--critic-config", l->critic_file, "Critic settings (YAML)");
  labels->add_option("--offline", l->offline, "Offline prior");
  labels->add_option("--online", l->online, "Online prior");
  labels->add_option("--scale", l->scale, "small (3,000 scenes, < 1 h here) or paper (28,454)");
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
  labels->callback([l] { runLabels(*l); });

  auto t = std::make_shared<CriticTrainOptions>();
  CLI::App* train = app.get_subcommand("train")->add_subcommand(
      "critic",
      "Train the Execution-Aware Critic ensemble on a label file; calibrate tau_EAC; report the "
      "held-out quality (LibTorch)");
  train->add_option("--data", t->data, "Labels (talon dataset critic)")->required();
  train->add_option("--out", t->out, "Output model (safetensors)")->required();
  train->add_option("--critic-config", t->critic_file, "Critic settings (YAML)");
  train->add_option("--report", t->report,
                    "Quality report JSON (default: OUT.quality.json; a .png beside it)");
  train->add_option("--seed", t->seed, "Seed (default: the config's)")
      ->each([t](const std::string&) { t->seed_given = true; });
  train->add_option("--epochs", t->epochs, "Epoch limit (default: the config's)")
      ->check(CLI::Range(1, 100000));
  train->callback([t] { runTrainCritic(*t); });

  auto v = std::make_shared<SelectOptions>();
  CLI::App* select = app.get_subcommand("eval")->add_subcommand(
      "select",
      "Q2: Online mean, Cost-first K4, EAC fixed K4, EAC deployed and Oracle K4 on the same "
      "flown candidates; the Q1 EAC column");
  addCriticEvalOptions(select, v.get(), "Condition seed (disjoint from the labels')");
  select->callback([v] { runSelect(*v); });

  auto g = std::make_shared<GraspCostOptions>();
  CLI::App* gc = app.get_subcommand("eval")->add_subcommand(
      "grasp-cost",
      "Q5: the prescribed PVO grasping cost vs the frozen critic's energy as the cost, from the "
      "same Online initializations, flown; recoveries, harms and feature contributions");
  addCriticEvalOptions(gc, g.get(), "Condition seed (disjoint from the labels' and Q1/Q2's)");
  gc->callback([g] { runGraspCostEval(*g); });

  auto f = std::make_shared<FeedbackOptions>();
  CLI::App* fb = app.get_subcommand("eval")->add_subcommand(
      "feedback",
      "Q3: execution feedback in the prior (GSD, RIR, EGJE; one call each) vs after optimization "
      "(EAC deployed), paired against Online on the same flown scenes");
  addCriticEvalOptions(fb, f.get(), "Condition seed (Q1 and Q2 use 900: the same scenes)");
  fb->add_option("--gsd", f->gsd, "GSD prior (talon evolve --gate execution)");
  fb->add_option("--rir", f->rir, "RIR prior (talon evolve --gate execution --recovery-only)");
  fb->add_option("--egje", f->egje, "EGJE prior (talon evolve --gate execution from Offline)");
  fb->callback([f] { runFeedbackEval(*f); });
}

}  // namespace talon::cli
