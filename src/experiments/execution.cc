#include "talon/experiments/execution.h"

#include <atomic>
#include <mutex>

#include "talon/core/parallel.h"
#include "talon/opt/optimizer.h"

namespace talon::experiments {

std::vector<ExecutionRun> runExecution(const robot::RobotParams& robot, const scene::Scene& scene,
                                       const opt::OptimizerSettings& optimizer,
                                       const init::HeuristicSettings& heuristic,
                                       const sim::SimSettings& sim_settings, int conditions,
                                       std::uint64_t seed, int threads,
                                       const std::function<void(int, int)>& progress) {
  const sim::Simulator simulator(robot, scene, sim_settings);
  const init::HeuristicInitializer init(robot, scene, heuristic, optimizer.pieces,
                                        optimizer.grasp_waypoint);
  std::vector<ExecutionRun> runs(conditions);
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  parallelFor(
      conditions, threads, [&] { return opt::WholeBodyProblem(robot, scene, optimizer); },
      [&](opt::WholeBodyProblem& problem, int k) {
        ExecutionRun& run = runs[k];
        run.index = k;
        problem.setCondition(scene::sampleCondition(scene.conditions, seed, k));
        const init::HeuristicResult h = init.initialize(problem.start(), problem.end());
        run.planned = h.ok;
        if (h.ok) {
          const opt::OptimizationResult r = opt::optimize(problem, h.z);
          run.passed = r.passed;
          run.objective = r.objective;
          traj::MincoS3 minco;
          problem.buildTrajectory(r.z, &minco);
          run.outcome = simulator.run(
              sim::Reference::fromMinco(minco, r.grasp_time_s, sim_settings.reference_rate_hz), k);
        }
        const int d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(d, conditions);
        }
      });
  return runs;
}

}  // namespace talon::experiments
