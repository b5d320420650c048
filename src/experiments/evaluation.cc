#include "talon/experiments/evaluation.h"

#include <fmt/format.h>

#include <filesystem>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/experiments/budget.h"
#include "talon/experiments/execution.h"
#include "talon/experiments/feedback.h"
#include "talon/experiments/grasp_cost.h"
#include "talon/experiments/init_comparison.h"
#include "talon/experiments/selection.h"
#include "talon/experiments/waypoint_count.h"
#include "talon/view/plot.h"

namespace talon::experiments {

namespace {
// The request's progress for one stage (empty when there is none).
std::function<void(int, int)> stage(const StudyProgress& progress, const std::string& name) {
  if (!progress) return {};
  return [progress, name](int done, int total) { progress(name, done, total); };
}

void checkConditions(const EvalRequest& r) {
  if (r.conditions < 1) throw InputError("--conditions must be >= 1");
}
}  // namespace

EvaluationFiles evaluationFiles(const std::string& out, const std::vector<NamedPath>& inputs) {
  const std::string name = std::filesystem::path(out).filename().string();
  if (name.size() <= 5 || name.substr(name.size() - 5) != ".json")
    throw InputError("--out " + out +
                     ": name a .json file (the .md table and the .png figure are written beside "
                     "it under the same name)");
  const std::string stem = out.substr(0, out.size() - 5);
  EvaluationFiles files{out, stem + ".md", stem + ".png"};
  for (const std::string& path : {files.json, files.markdown, files.figure}) {
    refuseOverlappingFiles({{"--out", path}}, inputs);
    checkWritable(path, true);
  }
  return files;
}

void writeEvaluation(const EvaluationFiles& files, const Evaluation& e) {
  writeOutput(files.json, e.json.dump(1) + "\n");
  writeOutput(files.markdown, e.markdown);
  if (!e.plotter.empty()) view::plot(e.plotter, {files.json, files.figure});
}

Evaluation evalInit(const deploy::Session& session, const EvalRequest& request,
                    const std::vector<std::string>& methods, const std::string& offline_prior,
                    bool fly) {
  checkConditions(request);
  const planner::Pipeline& pipeline = session.pipeline();
  const auto owned = namedInitializers(pipeline, methods, offline_prior, session.files().prior);
  const InitComparison c =
      compareInitializers(session, initializerViews(owned), request.seed, request.conditions,
                          request.threads, request.progress, fly);
  nlohmann::ordered_json j =
      comparisonJson(c, request.seed, pipeline.optimizer().calibration.tau_J);
  j["pass_test"] = enumName(pipeline.optimizer().calibration.test);  // what tau_J bounds
  return {j, comparisonMarkdown(c), "plot_eval_init.py"};
}

Evaluation evalSelect(const deploy::Session& session, const EvalRequest& request) {
  checkConditions(request);
  const deploy::DeployedPlanner& planner = session.deployed();
  const auto scenes = runSelection(
      session, request.conditions, request.seed, request.threads,
      stage(request.progress,
            fmt::format("{} candidates per scene, flown: scenes", planner.maxCalls())));
  nlohmann::ordered_json j =
      selectionJson(scenes, request.seed, planner.tau(), session.pipeline().scene().task);
  j["critic"] = session.files().critic;
  j["online"] = session.files().prior;
  return {j, selectionMarkdown(j), "plot_eval_select.py"};
}

Evaluation evalFeedback(const deploy::Session& session, const EvalRequest& request,
                        const FeedbackPriors& priors) {
  checkConditions(request);
  const planner::Pipeline& pipeline = session.pipeline();
  std::vector<std::unique_ptr<planner::PriorInitializer>> owned;
  std::vector<std::pair<std::string, const planner::Initializer*>> designs;
  for (const auto& [name, path] :
       std::vector<std::pair<std::string, std::string>>{{"online", session.files().prior},
                                                        {"gsd", priors.gsd},
                                                        {"rir", priors.rir},
                                                        {"egje", priors.egje}}) {
    owned.push_back(pipeline.prior(path, name));
    designs.emplace_back(name, owned.back().get());
  }
  const FeedbackScenes scenes =
      runFeedback(session, designs, true, request.conditions, request.seed, request.threads,
                  stage(request.progress, "Online, GSD, RIR, EGJE, EAC deployed, flown: scenes"));
  nlohmann::ordered_json j = feedbackJson(scenes, request.seed);
  j["models"] = {{"online", session.files().prior},
                 {"gsd", priors.gsd},
                 {"rir", priors.rir},
                 {"egje", priors.egje},
                 {"critic", session.files().critic}};
  return {j, feedbackMarkdown(j), "plot_eval_feedback.py"};
}

Evaluation evalConsistency(const deploy::Session& session, const std::vector<std::string>& methods,
                           const std::string& offline_prior, ConsistencyOptions options,
                           const StudyProgress& progress) {
  const planner::Pipeline& pipeline = session.pipeline();
  const auto owned = namedInitializers(pipeline, methods, offline_prior, session.files().prior);
  nlohmann::ordered_json j = runConsistency(pipeline, initializerViews(owned), options, progress);
  return {j, consistencyMarkdown(j), "plot_eval_consistency.py"};
}

Evaluation evalGraspCost(const deploy::Session& session, const EvalRequest& request) {
  checkConditions(request);
  const planner::PriorInitializer init = session.prior();
  const auto scenes = runGraspCost(
      session, init, request.conditions, request.seed, request.threads,
      stage(request.progress, "PVO and EAC cost from the Online prediction, flown: scenes"));
  nlohmann::ordered_json j =
      graspCostJson(scenes, *session.learnedCost(), session.criticSettings().score, request.seed);
  j["critic"] = session.files().critic;
  j["online"] = session.files().prior;
  return {j, graspCostMarkdown(j), "plot_eval_grasp_cost.py"};
}

Evaluation evalLandscape(const deploy::Session& session, const scene::Condition& condition,
                         const LandscapeSettings& settings, const StudyProgress& progress) {
  settings.validate();  // before the session loads anything
  const planner::Pipeline& pipeline = session.pipeline();
  const auto levels = runLandscape(pipeline, condition, settings, stage(progress, "optimizations"));
  return {landscapeJson(pipeline, condition, settings, levels),
          landscapeMarkdown(condition, settings, levels), "plot_landscape.py"};
}

Evaluation evalExecution(const deploy::Session& session, const EvalRequest& request,
                         const deploy::InitSpec& init) {
  checkConditions(request);
  const std::unique_ptr<planner::Initializer> initializer = session.initializer(init);
  const auto runs = runExecution(session, *initializer, request.conditions, request.seed,
                                 request.threads, stage(request.progress, "plans, flown"));
  const scene::TaskKind task = session.pipeline().scene().task;
  return {executionJson(runs, request.seed, task), executionMarkdown(runs, request.seed, task), ""};
}

Evaluation evalWaypoints(const deploy::Session& session, const EvalRequest& request,
                         const std::vector<int>& counts) {
  if (counts.empty()) throw InputError("--counts: name at least one count of waypoints");
  const planner::Pipeline& pipeline = session.pipeline();
  std::vector<scene::Condition> conditions;
  for (int k = 0; k < request.conditions; ++k)
    conditions.push_back(pipeline.sampleCondition(request.seed, k));
  nlohmann::ordered_json j =
      runWaypointCount(pipeline, conditions, counts, stage(request.progress, "optimizations"));
  return {j, waypointCountMarkdown(j), "plot_waypoints.py"};
}

Evaluation evalBudget(const deploy::Session& session, const EvalRequest& request,
                      std::vector<int> caps, const std::vector<std::string>& methods,
                      const std::string& offline_prior) {
  checkConditions(request);
  if (caps.empty()) caps = defaultBudgetCaps();
  const nlohmann::ordered_json j =
      runBudget(session, caps, methods, offline_prior, request.seed, request.conditions,
                request.threads, stage(request.progress, "plans"));
  return {j, budgetMarkdown(j), "plot_budget.py"};
}

}  // namespace talon::experiments
