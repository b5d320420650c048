#include "talon/experiments/landscape.h"

#include <algorithm>
#include <numeric>

#include "talon/core/rng.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"

namespace talon::experiments {

VecX randomInitialization(const opt::WholeBodyProblem& problem, Rng& rng) {
  const int m = problem.settings().pieces;
  const Vec3 grasp_b = problem.graspPoint() + Vec3(0.0, 0.0, 0.24);
  const Vec3 lo = problem.start().cwiseMin(problem.end()).cwiseMin(grasp_b) - Vec3(0.2, 0.5, 0.2);
  const Vec3 hi = problem.start().cwiseMax(problem.end()).cwiseMax(grasp_b) + Vec3(0.2, 0.5, 0.4);
  VecX z(7 * m - 6);
  for (int i = 0; i + 1 < m; ++i) {
    for (int k = 0; k < 3; ++k)
      z[6 * i + k] = rng.uniform(lo[k], hi[k]);
    z[6 * i + 3] = rng.uniform(-0.06, 0.06);
    z[6 * i + 4] = rng.uniform(-0.06, 0.06);
    z[6 * i + 5] = rng.uniform(-0.22, -0.08);
  }
  for (int i = 0; i < m; ++i)
    z[6 * (m - 1) + i] = rng.uniform(0.3, 1.5);
  return z;
}

VecX pathSignature(const opt::WholeBodyProblem& problem, const VecX& z) {
  traj::MincoS3 minco;
  problem.buildTrajectory(z, &minco);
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

std::array<LandscapeLevel, 4> runLandscape(const robot::RobotParams& robot,
                                           const scene::Scene& scene,
                                           const opt::OptimizerSettings& settings,
                                           const scene::Condition& condition,
                                           const LandscapeSettings& landscape,
                                           const std::function<void(int, int)>& progress) {
  std::array<LandscapeLevel, 4> levels;
  const int total = 4 * landscape.initializations;
  int done = 0;
  for (int l = 0; l < 4; ++l) {
    opt::OptimizerSettings s = settings;
    s.objective = static_cast<opt::ObjectiveLevel>(l);
    opt::WholeBodyProblem problem(robot, scene, s);
    problem.setCondition(condition);
    LandscapeLevel& level = levels[l];
    level.level = s.objective;
    // The same initializations for every level.
    Rng rng(landscape.seed);
    for (int k = 0; k < landscape.initializations; ++k) {
      LandscapeRun run;
      run.z0 = randomInitialization(problem, rng);
      const opt::OptimizationResult r = opt::optimize(problem, run.z0);
      run.z = r.z;
      run.signature = pathSignature(problem, r.z);
      run.objective = r.objective;
      run.iterations = r.iterations;
      run.usable = opt::inspect(problem, r.z, 1e-3).usable;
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

}  // namespace talon::experiments
