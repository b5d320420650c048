#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/experiments/execution.h"
#include "talon/experiments/landscape.h"

namespace talon::cli {

namespace {

struct LandscapeOptions {
  PlannerFiles files;
  experiments::LandscapeSettings settings;
  std::string condition = "-1.5,0.0,0.5,1.5,0.0,0.5";
  std::string out = "out/landscape";
};

nlohmann::ordered_json pathJson(const opt::WholeBodyProblem& problem, const VecX& z) {
  traj::MincoS3 minco;
  problem.buildTrajectory(z, &minco);
  nlohmann::ordered_json pb = nlohmann::ordered_json::array(), pe = pb;
  const double total = minco.totalDuration();
  for (int k = 0; k <= 100; ++k) {
    const double t = total * k / 100.0;
    const Vec6 p = minco.position(t), v = minco.velocity(t), a = minco.acceleration(t),
               j = minco.jerk(t);
    const Vec3 e =
        problem.endEffector()
            .evaluate(p.head<3>(), v.head<3>(), a.head<3>(), j.head<3>(), p.tail<3>(), v.tail<3>())
            .p_W;
    pb.push_back({p.x(), p.y(), p.z()});
    pe.push_back({e.x(), e.y(), e.z()});
  }
  return {{"p_b", pb}, {"p_e_W", pe}};
}

void runLandscape(const LandscapeOptions& o) {
  if (o.settings.initializations < 1) throw InputError("--inits must be >= 1");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const std::vector<double> c = parseNumbers(o.condition, 6, "--condition");
  const scene::Condition condition = scene::Condition::fromVector(Eigen::Map<const Vec6>(c.data()));
  std::filesystem::create_directories(o.out);
  const auto levels = experiments::runLandscape(
      setup.robot, setup.scene, setup.optimizer, condition, o.settings, [](int done, int total) {
        if (done % 20 == 0 || done == total)
          std::cerr << fmt::format("\rlandscape: {}/{} optimizations", done, total) << std::flush;
      });
  std::cerr << "\n";
  nlohmann::ordered_json j;
  j["condition"] = c;
  j["initializations"] = o.settings.initializations;
  j["seed"] = o.settings.seed;
  j["cluster_radius_m"] = o.settings.cluster_radius_m;
  j["near_best_fraction"] = o.settings.near_best_fraction;
  j["levels"] = nlohmann::ordered_json::array();
  std::string md = fmt::format(
      "# Landscape under progressive grasp requirements\n\n"
      "Condition c = [{}], {} random initializations per objective (seed {}), the same for every\n"
      "objective; local solutions merged below {} m RMS distance of the whole-body path (21 "
      "normalized times).\n\n"
      "| objective | best J | median J | runs within {:.0f} % of best | distinct local solutions | "
      "solutions holding 90 % of runs | usable runs |\n|---|---|---|---|---|---|---|\n",
      o.condition, o.settings.initializations, o.settings.seed, o.settings.cluster_radius_m,
      100 * o.settings.near_best_fraction);
  for (int l = 0; l < 4; ++l) {
    const experiments::LandscapeLevel& level = levels[l];
    opt::OptimizerSettings s = setup.optimizer;
    s.objective = level.level;
    opt::WholeBodyProblem problem(setup.robot, setup.scene, s);
    problem.setCondition(condition);
    std::vector<double> js;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const auto& r : level.runs) {
      js.push_back(r.objective);
      runs.push_back({{"objective", r.objective},
                      {"iterations", r.iterations},
                      {"cluster", r.cluster},
                      {"usable", r.usable}});
    }
    std::sort(js.begin(), js.end());
    int covering = 0, covered = 0;
    std::vector<int> counts;
    for (const auto& sol : level.solutions)
      counts.push_back(sol.count);
    std::sort(counts.rbegin(), counts.rend());
    for (int n : counts) {
      if (covered >= 0.9 * level.runs.size()) break;
      covered += n;
      ++covering;
    }
    nlohmann::ordered_json sols = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < level.solutions.size(); ++k) {
      const auto& sol = level.solutions[k];
      nlohmann::ordered_json e{{"objective", sol.objective}, {"count", sol.count}};
      if (k < 6) e["path"] = pathJson(problem, level.runs[sol.representative].z);
      sols.push_back(e);
    }
    j["levels"].push_back({{"level", l},
                           {"best_objective", level.best_objective},
                           {"median_objective", js[js.size() / 2]},
                           {"near_best", level.near_best},
                           {"distinct_solutions", level.solutions.size()},
                           {"solutions_covering_90_percent", covering},
                           {"usable", level.usable},
                           {"solutions", sols},
                           {"runs", runs}});
    md += fmt::format("| J^({}) | {:.1f} | {:.1f} | {} / {} | {} | {} | {} |\n", l,
                      level.best_objective, js[js.size() / 2], level.near_best, level.runs.size(),
                      level.solutions.size(), covering, level.usable);
  }
  writeFileAtomic(o.out + "/landscape.json", j.dump(1) + "\n");
  writeFileAtomic(o.out + "/landscape.md", md);
  std::cout << md;
  const std::string command = fmt::format(
      "/usr/bin/python3 '{}/tools/plot_landscape.py' '{}/landscape.json' '{}/landscape.png'",
      TALON_SOURCE_DIR, o.out, o.out);
  if (std::system(command.c_str()) != 0)
    throw InputError("the landscape plotter failed (needs matplotlib)");
  std::cout << "wrote " << o.out << "/landscape.{json,md,png}\n";
}

struct ExecutionOptions {
  PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  int conditions = 200;
  std::uint64_t seed = 7;
  int jobs = 0;
  std::string out = "out/execution";
};

void runExecutionStudy(const ExecutionOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const sim::SimSettings sim_settings = sim::loadSimSettings(o.sim_file);
  const int threads = threadCount(o.jobs);
  const auto runs = experiments::runExecution(
      setup.robot, setup.scene, setup.optimizer, setup.heuristic, sim_settings, o.conditions,
      o.seed, threads, [](int d, int n) {
        if (d % 10 == 0 || d == n)
          std::cerr << fmt::format("\rexecution: {}/{}", d, n) << std::flush;
      });
  std::cerr << "\n";
  std::filesystem::create_directories(o.out);
  std::map<std::string, int> reasons;
  int planned = 0, passed = 0, contact = 0, lift = 0, complete = 0, passed_failed = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& r : runs) {
    planned += r.planned;
    passed += r.passed;
    contact += r.outcome.contact;
    lift += r.outcome.lift;
    complete += r.outcome.complete;
    if (r.planned) ++reasons[sim::failureName(r.outcome.failure)];
    passed_failed += (r.passed && !r.outcome.complete);
    list.push_back({{"index", r.index},
                    {"planned", r.planned},
                    {"passed", r.passed},
                    {"objective", r.objective},
                    {"contact", r.outcome.contact},
                    {"lift", r.outcome.lift},
                    {"complete", r.outcome.complete},
                    {"failure", sim::failureName(r.outcome.failure)},
                    {"detail", r.outcome.detail},
                    {"object_mass_kg", r.outcome.scene.object_mass_kg},
                    {"friction", r.outcome.scene.friction},
                    {"ee_offset_at_touch_m", r.outcome.ee_offset_at_touch_m},
                    {"tracking_rms_m", r.outcome.tracking_rms_m}});
  }
  const int n = o.conditions;
  nlohmann::ordered_json j{{"conditions", n},
                           {"seed", o.seed},
                           {"planned", planned},
                           {"passed", passed},
                           {"contact_rate", static_cast<double>(contact) / n},
                           {"lift_rate", static_cast<double>(lift) / n},
                           {"complete_rate", static_cast<double>(complete) / n},
                           {"failure_reasons", reasons},
                           {"passed_but_failed", passed_failed},
                           {"passed_but_failed_fraction",
                            passed > 0 ? static_cast<double>(passed_failed) / passed : 0.0},
                           {"runs", list}};
  writeFileAtomic(o.out + "/execution.json", j.dump(1) + "\n");
  std::string md = fmt::format(
      "Heuristic -> optimizer -> simulator on {} conditions (seed {}):\n\n"
      "| quantity | value |\n|---|---|\n| planned | {} |\n| pass (J <= tau_J) | {} ({:.1f} %) |\n"
      "| contact | {:.1f} % |\n| lift | {:.1f} % |\n| complete success | {:.1f} % |\n"
      "| passing tau_J but failing in execution | {} of {} ({:.2f} %) |\n",
      n, o.seed, planned, passed, 100.0 * passed / n, 100.0 * contact / n, 100.0 * lift / n,
      100.0 * complete / n, passed_failed, passed,
      passed > 0 ? 100.0 * passed_failed / passed : 0.0);
  for (const auto& [reason, count] : reasons)
    md += fmt::format("| outcome `{}` | {} |\n", reason, count);
  writeFileAtomic(o.out + "/execution.md", md);
  std::cout << md << "wrote " << o.out << "/execution.{json,md}\n";
}

}  // namespace

void registerExperimentCommands(CLI::App& app) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's experiments");
  exp->require_subcommand(1);
  auto o = std::make_shared<LandscapeOptions>();
  CLI::App* land = exp->add_subcommand(
      "landscape", "Local solutions under J^(0)..J^(3) from random initializations");
  o->files.addOptions(land);
  land->add_option("--inits", o->settings.initializations, "Random initializations per objective")
      ->capture_default_str();
  land->add_option("--seed", o->settings.seed, "Seed of the initializations")
      ->capture_default_str();
  land->add_option("--condition", o->condition, "Condition (local frame), 6 numbers")
      ->capture_default_str();
  land->add_option("--cluster-radius", o->settings.cluster_radius_m,
                   "Merge radius of local solutions [m]")
      ->capture_default_str();
  land->add_option("--out", o->out, "Output directory")->capture_default_str();
  land->callback([o] { runLandscape(*o); });

  auto e = std::make_shared<ExecutionOptions>();
  CLI::App* ex = exp->add_subcommand(
      "execution", "Plan from the heuristic and fly: success rate and failure reasons");
  e->files.addOptions(ex);
  ex->add_option("--sim", e->sim_file, "Simulator settings (YAML)")->capture_default_str();
  ex->add_option("--conditions", e->conditions, "Number of conditions")->capture_default_str();
  ex->add_option("--seed", e->seed, "Condition seed")->capture_default_str();
  ex->add_option("--jobs", e->jobs, "Threads (default: all cores)");
  ex->add_option("--out", e->out, "Output directory")->capture_default_str();
  ex->callback([e] { runExecutionStudy(*e); });
}

}  // namespace talon::cli
