#include "talon/opt/optimizer.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "talon/init/heuristic.h"
#include "talon/opt/inspection.h"

namespace talon::opt {
namespace {

// Condition k of seed s of the scene's sampler, with the default robot's clearances.
scene::Condition sampledCondition(const scene::Scene& scene, std::uint64_t seed, std::uint64_t k) {
  const robot::RobotParams robot;
  return scene::ConditionSampler(scene, robot.platform.collision_radius_m + 0.03,
                                 robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06)
      .sample(seed, k);
}

TEST(Optimizer, HeuristicGraspBecomesUsable) {
  const robot::RobotParams robot;
  const scene::Scene scene = scene::loadScene(scene::defaultScenePath());
  OptimizerSettings settings = loadOptimizerSettings(defaultOptimizerPath());
  // The full (offline) budget: the heuristic needs more than tau_iter to converge.
  settings.lbfgs.max_iterations = settings.lbfgs.offline_max_iterations;
  const ProblemModel problem(robot, scene, settings);
  Workspace ws(problem);
  const init::HeuristicInitializer h(robot, scene, init::HeuristicSettings{}, traj::ZLayout{});
  for (int k = 0; k < 5; ++k) {
    const scene::Condition c = sampledCondition(scene, 21, k);
    const Endpoints ends = problem.endpoints(c);
    const init::HeuristicResult init = h.initialize(ends.start_W, ends.end_W);
    ASSERT_TRUE(init.ok);
    const TrajectoryReport before = inspect(problem, c, init.z);
    EXPECT_FALSE(before.usable);  // the heuristic alone does not meet the grasp requirements
    const OptimizationResult r = optimize(problem, c, init.z, ws);
    EXPECT_EQ(r.status, SolveStatus::kConverged) << r.message;
    EXPECT_LT(r.objective, problem.evaluate(c, problem.variablesFromZ(init.z), nullptr, ws));
    const TrajectoryReport after = inspect(problem, c, r.z, 1e-3);
    EXPECT_TRUE(after.usable) << after.failure;
    EXPECT_LE(r.grasp.position_m, 0.01);
    EXPECT_LE(r.grasp.velocity_m_s, 0.1);
    EXPECT_LE(r.grasp.thrust_direction_deg, 5.0);
    // The breakdown adds up to the objective.
    double sum = 0.0;
    for (double t : r.terms)
      sum += t;
    EXPECT_NEAR(sum, r.objective, 1e-9 * r.objective);
    // Within the limits and clear of the scene on the optimizer's own sample grid too.
    const TrajectoryReport grid = inspect(
        problem, c, r.z, settings.layout().durations(r.z).minCoeff() / settings.samples_per_piece);
    EXPECT_LE(grid.worst_limit_ratio, 1.02);
    int clearances = 0;
    for (const CheckResult& check : grid.checks)
      if (check.spec.kind == CheckKind::kClearance) {
        EXPECT_GE(check.value, 0.0) << check.spec.key;
        ++clearances;
      }
    EXPECT_EQ(clearances,
              6);  // platform, arm, pads, carried object, end effector vs object, ground
    EXPECT_GT(r.iterations, 0);
    EXPECT_GE(r.evaluations, r.iterations);
  }
}

TEST(Inspection, FlagsATrajectoryThroughTheTable) {
  const robot::RobotParams robot;
  const scene::Scene scene = scene::Scene::defaultScene();
  const ProblemModel problem(robot, scene, loadOptimizerSettings(defaultOptimizerPath()));
  // Straight through the table.
  const scene::Condition c{scene.worldToLocal(Vec3(-1.5, 0, 0.5)),
                           scene.worldToLocal(Vec3(1.5, 0, 0.5))};
  VecX z(36);
  for (int i = 0; i < 5; ++i)
    z.segment<6>(6 * i) << Vec3(-1.5 + 0.5 * (i + 1), 0, 0.5), robot.delta.home_D_m;
  z.tail(6).setConstant(0.8);
  const TrajectoryReport r = inspect(problem, c, z);
  EXPECT_FALSE(r.usable);
  ASSERT_NE(r.check("platform_clearance_m"), nullptr);
  EXPECT_LT(r.check("platform_clearance_m")->value, 0.0);
  EXPECT_FALSE(r.check("platform_clearance_m")->passed);
}

}  // namespace
}  // namespace talon::opt
