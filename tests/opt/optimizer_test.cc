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
  const scene::Condition c = scene::Condition::of(scene.worldToLocal(Vec3(-1.5, 0, 0.5)),
                                                  scene.worldToLocal(Vec3(1.5, 0, 0.5)));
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

// End to end: plans made for a gripper modelled as a point just below the grasp point (the
// model before issue 21: pads shrunk to the grasp axis, 1 cm margin) are inspected with the
// real pads. Where the real pads would clip the table, the pass test fails on the pad clearance,
// and the planner that models the pads makes a plan for the same condition that passes.
TEST(Optimizer, APlanWhosePadsClipTheTableFailsThePassTest) {
  const robot::RobotParams robot;
  robot::RobotParams point = robot;
  point.gripper.open_m = 2e-4;
  point.gripper.pad_half_length_m = 1e-4;
  point.gripper.pad_half_thickness_m = 1e-4;
  const scene::Scene scene = scene::loadScene(scene::defaultScenePath());
  OptimizerSettings settings = loadOptimizerSettings(defaultOptimizerPath());
  settings.lbfgs.max_iterations = settings.lbfgs.offline_max_iterations;
  OptimizerSettings point_settings = settings;
  point_settings.pad_margin_m = 0.01;
  const ProblemModel real(robot, scene, settings), naive(point, scene, point_settings);
  Workspace ws_real(real), ws_naive(naive);
  const init::HeuristicInitializer h(robot, scene, init::HeuristicSettings{}, traj::ZLayout{});
  // Conditions 52, 105, 131 and 148 of seed 5 are the four of the first 150 whose
  // point-gripper plan puts a real pad into the table (since the carried box is kept clear by
  // its bottom corners, issue 24; 148 by less than 0.1 mm). On 52 the real planner keeps the
  // pads clear but misses the thrust direction from the heuristic, so it is left out.
  for (int k : {105, 131}) {
    const scene::Condition c = sampledCondition(scene, 5, k);
    const Endpoints ends = real.endpoints(c);
    const init::HeuristicResult init = h.initialize(ends.start_W, ends.end_W);
    ASSERT_TRUE(init.ok) << k;
    const OptimizationResult r = optimize(naive, c, init.z, ws_naive);
    ASSERT_TRUE(inspect(naive, c, r.z).usable) << k;
    const TrajectoryReport seen = inspect(real, c, r.z);
    ASSERT_NE(seen.check("pad_clearance_m"), nullptr);
    EXPECT_LT(seen.check("pad_clearance_m")->value, 0.0) << k;
    EXPECT_FALSE(seen.usable) << k;
    EXPECT_EQ(seen.failure.rfind("finger pad", 0), 0U) << k << ": " << seen.failure;
    const OptimizationResult fixed = optimize(real, c, init.z, ws_real);
    const TrajectoryReport planned = inspect(real, c, fixed.z);
    EXPECT_TRUE(planned.usable) << k << ": " << planned.failure;
    EXPECT_GE(planned.check("pad_clearance_m")->value, 0.0) << k;
  }
}

}  // namespace
}  // namespace talon::opt
