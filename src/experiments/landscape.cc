#include "talon/experiments/landscape.h"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/planner/trajectory_file.h"
#include "talon/traj/samples.h"

namespace talon::experiments {

VecX randomInitialization(const traj::ZLayout& layout, const opt::Endpoints& ends,
                          const Vec3& grasp_point_W, Rng& rng) {
  const Vec3 grasp_b = grasp_point_W + Vec3(0.0, 0.0, 0.24);
  const Vec3 lo = ends.start_W.cwiseMin(ends.end_W).cwiseMin(grasp_b) - Vec3(0.2, 0.5, 0.2);
  const Vec3 hi = ends.start_W.cwiseMax(ends.end_W).cwiseMax(grasp_b) + Vec3(0.2, 0.5, 0.4);
  VecX z(layout.size());
  for (int i = 0; i < layout.waypoints(); ++i) {
    for (int k = 0; k < 3; ++k)
      layout.platform(z, i)[k] = rng.uniform(lo[k], hi[k]);
    layout.endEffector(z, i)[0] = rng.uniform(-0.06, 0.06);
    layout.endEffector(z, i)[1] = rng.uniform(-0.06, 0.06);
    layout.endEffector(z, i)[2] = rng.uniform(-0.22, -0.08);
  }
  for (int i = 0; i < layout.pieces(); ++i)
    layout.duration(z, i) = rng.uniform(0.3, 1.5);
  return z;
}

VecX pathSignature(const traj::MincoS3& minco) {
  constexpr int kPoints = 21;
  VecX sig(6 * kPoints);
  for (int k = 0; k < kPoints; ++k)
    sig.segment<6>(6 * k) = minco.position(minco.totalDuration() * k / (kPoints - 1));
  return sig;
}

std::vector<LocalSolution> clusterSolutions(std::vector<LandscapeRun>* runs, double radius_m) {
  std::vector<int> order(runs->size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return (*runs)[a].objective < (*runs)[b].objective; });
  std::vector<LocalSolution> solutions;
  for (int idx : order) {
    LandscapeRun& run = (*runs)[idx];
    if (!std::isfinite(run.objective)) continue;
    const double points = run.signature.size() / 6.0;
    for (std::size_t c = 0; c < solutions.size(); ++c) {
      const VecX& rep = (*runs)[solutions[c].representative].signature;
      const double rms = std::sqrt((run.signature - rep).squaredNorm() / points);
      if (rms < radius_m) {
        run.cluster = static_cast<int>(c);
        ++solutions[c].count;
        break;
      }
    }
    if (run.cluster < 0) {
      run.cluster = static_cast<int>(solutions.size());
      solutions.push_back({idx, 1, run.objective});
    }
  }
  return solutions;
}

void LandscapeSettings::validate() const {
  if (initializations < 1 || initializations > kMaxInitializations)
    throw InputError(
        fmt::format("--inits must be in [1, {}] (got {})", kMaxInitializations, initializations));
  if (!(cluster_radius_m > 0.0) || !(cluster_radius_m <= kMaxClusterRadiusM))
    throw InputError(fmt::format("--cluster-radius must be in (0, {}] m (got {})",
                                 kMaxClusterRadiusM, cluster_radius_m));
  if (!(near_best_fraction >= 0.0) || !(near_best_fraction <= 1.0))
    throw InputError(
        fmt::format("near_best_fraction must be in [0, 1] (got {})", near_best_fraction));
}

std::array<LandscapeLevel, 4> runLandscape(const planner::Pipeline& pipeline,
                                           const scene::Condition& condition,
                                           const LandscapeSettings& landscape,
                                           const std::function<void(int, int)>& progress) {
  landscape.validate();
  std::array<LandscapeLevel, 4> levels;
  const int total = 4 * landscape.initializations;
  int done = 0;
  for (int l = 0; l < 4; ++l) {
    opt::OptimizerSettings s = pipeline.optimizer();
    s.objective_level = static_cast<opt::ObjectiveLevel>(l);
    const planner::Pipeline level_pipeline(pipeline.robot(), pipeline.scene(), s,
                                           pipeline.heuristicSettings());
    const opt::ProblemModel& model = level_pipeline.model();
    opt::Workspace workspace = level_pipeline.makeWorkspace();
    traj::MincoS3 minco;
    LandscapeLevel& level = levels[l];
    level.level = s.objective_level;
    // The same initializations for every level.
    Rng rng(landscape.seed);
    for (int k = 0; k < landscape.initializations; ++k) {
      LandscapeRun run;
      planner::InitResult guess;
      guess.ok = true;
      guess.method = "random";
      guess.z =
          randomInitialization(model.layout(), model.endpoints(condition), model.graspPoint(), rng);
      const planner::PlanResult r = level_pipeline.planFrom(condition, guess, workspace);
      run.z0 = guess.z;
      run.z = r.optimization.z;
      model.buildTrajectory(condition, run.z, &minco);
      run.signature = pathSignature(minco);
      run.objective = r.optimization.objective;
      run.iterations = r.optimization.iterations;
      run.usable = r.usable();
      level.usable += run.usable;
      level.runs.push_back(std::move(run));
      if (progress) progress(++done, total);
    }
    level.solutions = clusterSolutions(&level.runs, landscape.cluster_radius_m);
    level.best_objective = level.solutions.empty() ? 0.0 : level.solutions.front().objective;
    for (const LandscapeRun& run : level.runs)
      level.near_best +=
          run.objective <= (1.0 + landscape.near_best_fraction) * level.best_objective;
  }
  return levels;
}

namespace {
nlohmann::ordered_json pathJson(const opt::ProblemModel& model, const scene::Condition& condition,
                                const VecX& z) {
  traj::MincoS3 minco;
  model.buildTrajectory(condition, z, &minco);
  const traj::SampledTrajectory s =
      traj::SampledTrajectory::fromMinco(minco, 0.0, 100.0 / minco.totalDuration());
  return {{"p_b", planner::pointsJson(s.p_b)},
          {"p_e_W", planner::pointsJson(model.endEffectorPositions(s))}};
}

// Local solutions that hold 90 % of the runs.
int covering90(const LandscapeLevel& level) {
  std::vector<int> counts;
  for (const auto& sol : level.solutions)
    counts.push_back(sol.count);
  std::sort(counts.rbegin(), counts.rend());
  int covering = 0, covered = 0;
  for (int n : counts) {
    if (covered >= 0.9 * level.runs.size()) break;
    covered += n;
    ++covering;
  }
  return covering;
}

double medianObjective(const LandscapeLevel& level) {
  std::vector<double> js;
  for (const auto& r : level.runs)
    js.push_back(r.objective);
  std::sort(js.begin(), js.end());
  return js.empty() ? 0.0 : js[js.size() / 2];
}
}  // namespace

nlohmann::ordered_json landscapeJson(const planner::Pipeline& pipeline,
                                     const scene::Condition& condition,
                                     const LandscapeSettings& settings,
                                     const std::array<LandscapeLevel, 4>& levels) {
  nlohmann::ordered_json j;
  const Vec6 c = condition.vector();
  j["condition"] = std::vector<double>(c.data(), c.data() + 6);
  j["initializations"] = settings.initializations;
  j["seed"] = settings.seed;
  j["cluster_radius_m"] = settings.cluster_radius_m;
  j["near_best_fraction"] = settings.near_best_fraction;
  j["levels"] = nlohmann::ordered_json::array();
  for (int l = 0; l < 4; ++l) {
    const LandscapeLevel& level = levels[l];
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const auto& r : level.runs)
      runs.push_back({{"objective", r.objective},
                      {"iterations", r.iterations},
                      {"cluster", r.cluster},
                      {"usable", r.usable}});
    nlohmann::ordered_json sols = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < level.solutions.size(); ++k) {
      const auto& sol = level.solutions[k];
      nlohmann::ordered_json e{{"objective", sol.objective}, {"count", sol.count}};
      if (k < 6)
        e["path"] = pathJson(pipeline.model(), condition, level.runs[sol.representative].z);
      sols.push_back(e);
    }
    j["levels"].push_back({{"level", l},
                           {"best_objective", level.best_objective},
                           {"median_objective", medianObjective(level)},
                           {"near_best", level.near_best},
                           {"distinct_solutions", level.solutions.size()},
                           {"solutions_covering_90_percent", covering90(level)},
                           {"usable", level.usable},
                           {"solutions", sols},
                           {"runs", runs}});
  }
  return j;
}

std::string landscapeMarkdown(const scene::Condition& condition, const LandscapeSettings& settings,
                              const std::array<LandscapeLevel, 4>& levels) {
  const Vec6 c = condition.vector();
  std::string md = fmt::format(
      "# Landscape under progressive grasp requirements\n\n"
      "Condition c = [{:g}], {} random initializations per objective (seed {}), the same for "
      "every\nobjective; local solutions merged below {} m RMS distance of the whole-body path "
      "(21 normalized times).\n\n"
      "| objective | best J | median J | runs within {:.0f} % of best | distinct local solutions | "
      "solutions holding 90 % of runs | usable runs |\n|---|---|---|---|---|---|---|\n",
      fmt::join(c.data(), c.data() + 6, ","), settings.initializations, settings.seed,
      settings.cluster_radius_m, 100 * settings.near_best_fraction);
  for (int l = 0; l < 4; ++l) {
    const LandscapeLevel& level = levels[l];
    md += fmt::format("| J^({}) | {:.1f} | {:.1f} | {} / {} | {} | {} | {} |\n", l,
                      level.best_objective, medianObjective(level), level.near_best,
                      level.runs.size(), level.solutions.size(), covering90(level), level.usable);
  }
  return md;
}

}  // namespace talon::experiments
