#include "cli_util.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"

namespace talon::cli {

scene::Condition parseCondition(const std::string& text, const std::string& what) {
  // Six numbers (start, end) and the task's own entries after them (the gate's roll and pitch);
  // the planner checks the count against the scene's task.
  const int count = static_cast<int>(std::count(text.begin(), text.end(), ',')) + 1;
  constexpr int kMaxEntries = 16;
  if (count > kMaxEntries)
    throw InputError(fmt::format(
        "{}: {} numbers; a condition has 6 (start, end) and the task's entries, at most {}", what,
        count, kMaxEntries));
  const std::vector<double> c = parseNumbers(text, std::max(count, 6), what);
  return scene::Condition::fromVector(Eigen::Map<const VecX>(c.data(), static_cast<int>(c.size())));
}

CLI::Validator inputCheck(std::function<void(const std::string&)> parse, const std::string& name) {
  return CLI::Validator(
      [parse](std::string& text) {
        try {
          parse(text);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      "", name);
}

void addSessionOptions(CLI::App* app, deploy::SessionFiles* files, unsigned which,
                       std::string* offline_prior) {
  if (which & kPlannerFiles) {
    // Defined first: CLI11 runs the options' callbacks in the order they were added, so the
    // file options given beside --task override its defaults.
    const auto& names = EnumNames<scene::TaskKind>::names;
    app->add_option_function<std::string>(
        "--task",
        [files, offline_prior](const std::string& text) {
          const scene::TaskKind task = parseEnum<scene::TaskKind>(text, "--task");
          const deploy::SessionFiles defaults = deploy::SessionFiles::forTask(task);
          files->planner.scene = defaults.planner.scene;
          files->planner.optimizer = defaults.planner.optimizer;
          files->prior = defaults.prior;
          files->critic = defaults.critic;
          if (offline_prior != nullptr) *offline_prior = deploy::defaultOfflinePriorOf(task);
        },
        "The task: its scene and shipped models (config/scenes/TASK.yaml, models/TASK/; a file "
        "option beside it overrides them): " +
            detail::choiceList(names, std::size(names)));
    planner::PlannerFiles* p = &files->planner;
    app->add_option("--scene", p->scene, "Scene file (YAML)");
    app->add_option("--robot", p->robot, "Robot file (YAML)");
    app->add_option("--optimizer", p->optimizer, "Optimizer settings and calibration (YAML)");
    app->add_option("--heuristic", p->heuristic, "Heuristic initializer settings (YAML)");
  }
  if (which & kPriorFile)
    app->add_option("--prior,--online", files->prior, "The Online prior (safetensors)");
  if (which & kCriticFiles) {
    app->add_option("--critic", files->critic, "Critic model (safetensors)");
    app->add_option("--critic-config", files->critic_config, "Critic settings (YAML)");
  }
  if (which & kDeployFile)
    app->add_option("--deploy-config", files->deploy_config, "Deployment rule (YAML)");
  if (which & kSimFile) app->add_option("--sim", files->sim, "Simulator settings (YAML)");
}

void addRequestOptions(CLI::App* app, experiments::EvalRequest* request, int* jobs,
                       const std::string& seed_doc) {
  app->add_option("--conditions", request->conditions, "Number of scenes");  // bound in main.cc
  app->add_option("--seed", request->seed, seed_doc);
  app->add_option("--jobs", *jobs, "Threads (default: all cores; results do not depend on it)");
}

experiments::StudyProgress progressBars(const std::string& label) {
  auto bars = std::make_shared<std::map<std::string, Progress>>();
  return [bars, label](const std::string& stage, int done, int total) {
    bars->try_emplace(stage, label + " " + stage).first->second(done, total);
  };
}

experiments::EvalRequest withRun(experiments::EvalRequest request, int jobs,
                                 const std::string& label) {
  request.threads = threadCount(jobs);
  request.progress = progressBars(label);
  return request;
}

namespace {
std::string& invocationText() {
  static std::string text = "talon";
  return text;
}
bool& quietFlag() {
  static bool quiet = false;
  return quiet;
}
}  // namespace

void setInvocation(int argc, char** argv) {
  std::string text = "talon";
  for (int i = 1; i < argc; ++i) {
    text += " " + shellQuoted(argv[i]);
    if (std::string(argv[i]) == "--quiet") quietFlag() = true;
  }
  invocationText() = text;
}

const std::string& invocation() {
  return invocationText();
}

bool quietInvocation() {
  return quietFlag();
}

EvalOutputs EvalOutputs::of(const std::string& json) {
  const bool suffix = json.size() > 5 && json.substr(json.size() - 5) == ".json";
  const std::string stem = json.substr(0, json.size() - (suffix ? 5 : 0));
  return {json, stem + ".md", stem + ".png"};
}

void checkOutputs(const std::vector<std::string>& paths, bool create_directories) {
  for (const std::string& p : paths)
    if (!p.empty()) checkWritable(p, create_directories);
}

}  // namespace talon::cli
