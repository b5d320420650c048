#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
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
}

}  // namespace talon::cli
