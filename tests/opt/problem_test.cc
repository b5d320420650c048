#include "talon/opt/problem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "finite_difference.h"
#include "talon/core/paths.h"
#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/opt/optimizer.h"

namespace talon::opt {
namespace {

// Condition k of seed s of the scene's sampler, with the default robot's clearances.
scene::Condition sampledCondition(const scene::Scene& scene, std::uint64_t seed, std::uint64_t k) {
  const robot::RobotParams robot;
  return scene::ConditionSampler(scene, robot.platform.collision_radius_m + 0.03,
                                 robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06)
      .sample(seed, k);
}

TEST(SmoothHinge, IsTwiceContinuouslyDifferentiable) {
  const double mu = 0.1;
  double s = 0.0;
  EXPECT_EQ(smoothHinge(-1.0, mu, &s), 0.0);
  EXPECT_EQ(s, 0.0);
  // Value and slope continuous at mu; slope matches finite differences everywhere.
  double s_lo = 0.0, s_hi = 0.0;
  EXPECT_NEAR(smoothHinge(mu - 1e-12, mu, &s_lo), smoothHinge(mu + 1e-12, mu, &s_hi), 1e-11);
  EXPECT_NEAR(s_lo, s_hi, 1e-9);
  for (double x : {1e-3, 0.03, 0.07, 0.099, 0.2, 1.0}) {
    double slope = 0.0, dummy = 0.0;
    smoothHinge(x, mu, &slope);
    const double h = 1e-7;
    const double fd = (smoothHinge(x + h, mu, &dummy) - smoothHinge(x - h, mu, &dummy)) / (2 * h);
    EXPECT_NEAR(slope, fd, 1e-6) << x;
  }
  // Curvature is continuous: zero at both ends of the smoothing interval.
  double a = 0, b = 0;
  smoothHinge(1e-6, mu, &a);
  EXPECT_NEAR(a, 0.0, 1e-9);
  smoothHinge(mu - 1e-6, mu, &a);
  smoothHinge(mu - 2e-6, mu, &b);
  EXPECT_NEAR((a - b) / 1e-6, 0.0, 1e-3);
}

/// A scene with an obstacle so that every collision term can be active.
scene::Scene testScene() {
  scene::Scene s = scene::Scene::defaultScene();
  // The straight swoop, so that paths pass the obstacles.
  s.conditions.family = scene::ConditionFamily::kThrough;
  // Between the start/end boxes and the table, so that paths pass close by.
  s.obstacles.push_back(scene::Primitive::cylinder(Vec3(-0.5, 0.3, 1.0), 0.08, 2.0, "post"));
  s.obstacles.push_back(scene::Primitive::sphere(Vec3(0.6, -0.2, 1.2), 0.1, "ball"));
  return s;
}

class ProblemGradient : public ::testing::TestWithParam<int> {};

TEST_P(ProblemGradient, TermMatchesFiniteDifferencesWhereActive) {
  const Term term = static_cast<Term>(GetParam());
  const robot::RobotParams robot;
  const scene::Scene scene = testScene();
  OptimizerSettings all = loadOptimizerSettings(defaultOptimizerPath());
  const init::HeuristicInitializer heuristic(robot, scene, init::HeuristicSettings{},
                                             traj::ZLayout{});

  // Only this term's weight is kept.
  OptimizerSettings only = all;
  only.energy_weight = term == Term::kEnergy ? 1.0 : 0.0;
  only.time_weight = term == Term::kTime ? all.time_weight : 0.0;
  PenaltyWeights zero;
  zero.speed = zero.thrust = zero.tilt = zero.body_rate = zero.arm_feasibility = zero.servo_rate =
      zero.platform_collision = zero.arm_collision = zero.ground = zero.ee_penetration = 0.0;
  PenaltyWeights w = zero;
  switch (term) {
    case Term::kSpeed:
      w.speed = all.weights.speed;
      break;
    case Term::kThrust:
      w.thrust = all.weights.thrust;
      break;
    case Term::kTilt:
      w.tilt = all.weights.tilt;
      break;
    case Term::kBodyRate:
      w.body_rate = all.weights.body_rate;
      break;
    case Term::kArmFeasibility:
      w.arm_feasibility = all.weights.arm_feasibility;
      break;
    case Term::kServoRate:
      w.servo_rate = all.weights.servo_rate;
      break;
    case Term::kPlatformCollision:
      w.platform_collision = all.weights.platform_collision;
      break;
    case Term::kArmCollision:
      w.arm_collision = all.weights.arm_collision;
      break;
    case Term::kGround:
      w.ground = all.weights.ground;
      break;
    case Term::kEePenetration:
      w.ee_penetration = all.weights.ee_penetration;
      break;
    default:
      break;
  }
  only.weights = w;
  only.grasp_position_weight = term == Term::kGraspPosition ? all.grasp_position_weight : 0.0;
  only.grasp_velocity_weight = term == Term::kGraspVelocity ? all.grasp_velocity_weight : 0.0;
  only.grasp_orientation_weight =
      term == Term::kGraspOrientation ? all.grasp_orientation_weight : 0.0;

  const ProblemModel problem(robot, scene, only);
  const ProblemModel full(robot, scene, all);
  Workspace ws(problem), full_ws(full);
  Rng rng(1000 + GetParam());
  int checked = 0;
  for (int trial = 0; trial < 400 && checked < 4; ++trial) {
    const scene::Condition c = sampledCondition(scene, 5, trial);
    const Endpoints ends = problem.endpoints(c);
    const init::HeuristicResult h = heuristic.initialize(ends.start_W, ends.end_W);
    if (!h.ok) continue;  // e.g. a start inside the inflated post
    // Random points around the heuristic, some fast (short durations), some far off.
    VecX z = h.z;
    const double spread = rng.uniform(0.0, 0.5);
    for (int k = 0; k < 30; ++k)
      z[k] += spread * rng.normal() * (k % 6 < 3 ? 1.0 : 0.15);
    const double speedup = rng.uniform(0.3, 1.2);
    for (int k = 30; k < 36; ++k)
      z[k] *= speedup * std::exp(0.2 * rng.normal());
    const VecX x = problem.variablesFromZ(z);
    VecX grad;
    const double value = problem.evaluate(c, x, &grad, ws);
    if (!(ws.terms()[GetParam()] > 0.0)) continue;  // inactive here
    // The single-term problem's value is that term of the full objective.
    full.evaluate(c, x, nullptr, full_ws);
    EXPECT_NEAR(value, full_ws.terms()[GetParam()], 1e-9 * std::max(1.0, value));
    const double err = test::bestRelativeError(
        [&](const VecX& y) { return problem.evaluate(c, y, nullptr, ws); }, x, grad);
    EXPECT_LE(err, test::kFdRelTol) << termName(term) << " value " << value << " trial " << trial;
    ++checked;
  }
  EXPECT_GE(checked, 1) << "term " << termName(term) << " never active";
}

INSTANTIATE_TEST_SUITE_P(Terms, ProblemGradient, ::testing::Range(0, kNumPrescribedTerms),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(termName(static_cast<Term>(info.param)));
                         });

// The whole objective's gradient against finite differences at @p trials points of @p scene
// near the heuristic (seed @p seed; platform waypoints moved by 0.1 m, durations by 30 %
// log-normal). Returns in how many trials the term @p watched was active.
int checkTotalGradient(const scene::Scene& scene, const OptimizerSettings& settings, int trials,
                       std::uint64_t seed, Term watched = Term::kEePenetration,
                       const std::function<void(scene::Condition&, Rng&)>& edit = {}) {
  const robot::RobotParams robot;
  const ProblemModel problem(robot, scene, settings);
  Workspace ws(problem);
  const init::HeuristicInitializer heuristic(robot, scene, init::HeuristicSettings{},
                                             traj::ZLayout{});
  Rng rng(seed);
  int watched_active = 0;
  for (int trial = 0; trial < trials; ++trial) {
    scene::Condition c = sampledCondition(scene, 9, trial);
    const Endpoints ends = problem.endpoints(c);
    const init::HeuristicResult h = heuristic.initialize(ends.start_W, ends.end_W, c.task);
    if (edit) edit(c, rng);
    EXPECT_TRUE(h.ok) << h.message;
    if (!h.ok) continue;
    VecX z = h.z;
    for (int k = 0; k < 30; ++k)
      z[k] += 0.1 * rng.normal() * (k % 6 < 3 ? 1.0 : 0.2);
    for (int k = 30; k < 36; ++k)
      z[k] *= std::exp(0.3 * rng.normal());
    const VecX x = problem.variablesFromZ(z);
    VecX grad;
    problem.evaluate(c, x, &grad, ws);
    int active_penalties = 0;
    for (int t = static_cast<int>(Term::kSpeed); t <= static_cast<int>(Term::kEePenetration); ++t)
      active_penalties += ws.terms()[t] > 0.0;
    watched_active += ws.terms()[static_cast<int>(watched)] > 0.0;
    const double err = test::bestRelativeError(
        [&](const VecX& y) { return problem.evaluate(c, y, nullptr, ws); }, x, grad);
    EXPECT_LE(err, test::kFdRelTol)
        << "trial " << trial << ", " << active_penalties << " active penalties";
  }
  return watched_active;
}

TEST(Problem, TotalGradientMatchesFiniteDifferences) {
  checkTotalGradient(testScene(), loadOptimizerSettings(defaultOptimizerPath()), 10, 77);
}

// The place carries the object until t_g (the grasp after it): the carried box's clearance of
// the collection box's walls acts on the approach, and the objective's gradient stays exact.
TEST(Problem, PlaceCarriesTheObjectUntilTheReleaseAndItsGradientIsExact) {
  const robot::RobotParams robot;
  const scene::Scene place = scene::loadScene(dataPath("config/scenes/place.yaml"));
  ASSERT_EQ(place.task, scene::TaskKind::kPlace);
  const OptimizerSettings settings = loadOptimizerSettings(dataPath("config/place/optimizer.yaml"));
  const ProblemModel problem(robot, place, settings);
  const ProblemModel grasp(robot, scene::Scene::defaultScene(), settings);
  const scene::Condition c0 = sampledCondition(place, 9, 0);
  const Vec6 zero = Vec6::Zero();
  EXPECT_TRUE(problem.sampleState(zero, zero, zero, zero, 0.0, false, c0).carrying);
  EXPECT_FALSE(problem.sampleState(zero, zero, zero, zero, 0.0, true, c0).carrying);
  EXPECT_FALSE(grasp.sampleState(zero, zero, zero, zero, 0.0, false, c0).carrying);
  EXPECT_TRUE(grasp.sampleState(zero, zero, zero, zero, 0.0, true, c0).carrying);
  // The release point is the key point: the object's target grasp point raised by drop_m.
  EXPECT_NEAR((problem.graspPoint() - place.object.center_W_m).z(),
              0.5 * place.object.size_m.z() - place.grasp.depth_m + place.place.drop_m, 1e-12);

  EXPECT_GE(checkTotalGradient(place, settings, 8, 78, Term::kEePenetration), 1)
      << "no effector clearance (carried box, pads) was ever active";
}

// The moving task: the grasp point and velocity follow the object (its shift and velocity at
// t_g, a function of the durations), the object's keep-out and the carried box's ramp move with
// it (functions of each sample's time), and a replan starts in motion (the end effector off
// home, velocity and acceleration at the start). The objective's gradient stays exact.
TEST(Problem, AMovingTargetAndAStartInMotionKeepTheGradientExact) {
  const scene::Scene moving = scene::loadScene(dataPath("config/scenes/moving.yaml"));
  ASSERT_EQ(moving.task, scene::TaskKind::kMoving);
  const OptimizerSettings settings =
      loadOptimizerSettings(dataPath("config/moving/optimizer.yaml"));
  const auto inMotion = [](scene::Condition& c, Rng& rng) {
    ASSERT_EQ(c.task.size(), 2);
    scene::Condition::Motion m;
    m.p_D = robot::RobotParams().delta.home_D_m + Vec3(0.01, -0.02, -0.03);
    for (int k = 0; k < 6; ++k) {
      m.v[k] = 0.5 * rng.normal();
      m.a[k] = rng.normal();
    }
    c.start_motion = m;
    c.object_shift_m = Vec3(0.05 * rng.normal(), 0.05 * rng.normal(), 0.0);
  };
  EXPECT_GE(checkTotalGradient(moving, settings, 10, 79, Term::kEePenetration, inMotion), 1)
      << "no effector clearance (object keep-out, carried box, pads) was ever active";
  // The grasp position's target is where the object is at t_g.
  const robot::RobotParams robot;
  const ProblemModel problem(robot, moving, settings);
  scene::Condition c = sampledCondition(moving, 9, 0);
  c.task << 0.3, -0.2;
  c.object_shift_m = Vec3(0.02, 0.01, 0.0);
  const init::HeuristicInitializer heuristic(robot, moving, init::HeuristicSettings{},
                                             settings.layout());
  const Endpoints ends = problem.endpoints(c);
  const init::HeuristicResult h = heuristic.initialize(ends.start_W, ends.end_W, c.task);
  ASSERT_TRUE(h.ok) << h.message;
  traj::MincoS3 minco;
  problem.buildTrajectory(c, h.z, &minco);
  const GraspState g = problem.graspState(minco, c);
  const double t_g = problem.graspTime(h.z);
  const Vec3 target = moving.graspPoint() + c.object_shift_m + t_g * Vec3(0.3, -0.2, 0.0);
  for (const auto& term : problem.graspTerms()) {
    if (term->category() == Term::kGraspPosition) {
      EXPECT_NEAR(term->measure(g), (g.ee.p_W - target).norm(), 1e-12);
    } else if (term->category() == Term::kGraspVelocity) {
      EXPECT_NEAR(term->measure(g),
                  (g.ee.v_W - moving.grasp.v_des_W_m_s - Vec3(0.3, -0.2, 0.0)).norm(), 1e-12);
    }
  }
}

TEST(Problem, UnconstrainedCaseIsTheClosedFormMinimumJerk) {
  // J^(0) with no penalties: energy + rho T of a rest-to-rest flight. The optimum is the single
  // minimum-jerk quintic with T* = (3600 d^2 / rho)^(1/6) and J* = 1.2 rho T*, whatever the
  // split into pieces; the arm stays at home.
  const robot::RobotParams robot;
  scene::Scene empty = scene::Scene::defaultScene();
  empty.tables.clear();
  OptimizerSettings s = loadOptimizerSettings(defaultOptimizerPath());
  s.objective_level = ObjectiveLevel::kJ0;
  s.weights = PenaltyWeights{};
  s.weights.speed = s.weights.thrust = s.weights.tilt = s.weights.body_rate =
      s.weights.arm_feasibility = s.weights.servo_rate = s.weights.platform_collision =
          s.weights.arm_collision = s.weights.ground = s.weights.ee_penetration = 0.0;
  s.lbfgs.delta = 0.0;
  s.lbfgs.g_epsilon = 1e-12;
  s.lbfgs.max_iterations = 3000;
  const ProblemModel problem(robot, empty, s);
  Workspace ws(problem);
  const Vec3 start(0.0, 0.0, 1.5), end(3.0, 1.0, 2.0);
  const scene::Condition c =
      scene::Condition::of(empty.worldToLocal(start), empty.worldToLocal(end));
  const double d = (end - start).norm();
  const double t_star = std::pow(3600.0 * d * d / s.time_weight, 1.0 / 6.0);
  const double j_star = 1.2 * s.time_weight * t_star;

  // A poor initial guess: waypoints off the line, uneven durations.
  Rng rng(3);
  VecX z0(36);
  for (int i = 0; i < 5; ++i) {
    const Vec3 p = start + (end - start) * (i + 1) / 6.0 +
                   0.2 * Vec3(rng.normal(), rng.normal(), rng.normal());
    z0.segment<6>(6 * i) << p,
        robot.delta.home_D_m + 0.02 * Vec3(rng.normal(), rng.normal(), rng.normal());
  }
  z0.tail(6) << 0.3, 0.9, 0.5, 0.4, 0.8, 0.6;
  const OptimizationResult r = optimize(problem, c, z0, ws);
  EXPECT_NEAR(r.objective, j_star, 1e-6 * j_star) << statusName(r.status) << " " << r.message;
  traj::MincoS3 minco;
  problem.buildTrajectory(c, r.z, &minco);
  EXPECT_NEAR(minco.totalDuration(), t_star, 1e-3);
  double worst = 0.0;
  for (int k = 0; k <= 50; ++k) {
    const double t = minco.totalDuration() * k / 50.0;
    const double sn = t / minco.totalDuration();
    const Vec3 expected =
        start + (end - start) * (10 * std::pow(sn, 3) - 15 * std::pow(sn, 4) + 6 * std::pow(sn, 5));
    const Vec6 p = minco.position(t);
    worst = std::max(
        {worst, (p.head<3>() - expected).norm(), (p.tail<3>() - robot.delta.home_D_m).norm()});
  }
  EXPECT_LE(worst, 1e-3);
}

TEST(Problem, NonFiniteInputIsAStatusNotACrash) {
  const robot::RobotParams robot;
  const ProblemModel problem(robot, scene::Scene::defaultScene(),
                             loadOptimizerSettings(defaultOptimizerPath()));
  Workspace ws(problem);
  const scene::Condition c = scene::Condition::of(Vec3(-1.5, 0.0, 0.5), Vec3(1.5, 0.0, 0.5));
  VecX z = VecX::Ones(36);
  z[4] = NAN;
  EXPECT_EQ(optimize(problem, c, z, ws).status, SolveStatus::kInvalidInput);
  z[4] = 0.0;
  z[31] = -1.0;
  EXPECT_EQ(optimize(problem, c, z, ws).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(optimize(problem, c, VecX::Ones(5), ws).status, SolveStatus::kInvalidInput);
  VecX x = VecX::Ones(36);
  x[0] = INFINITY;
  EXPECT_TRUE(std::isinf(problem.evaluate(c, x, nullptr, ws)));
}

}  // namespace
}  // namespace talon::opt
