// The gate task's terms (terms_gate.cc): every gradient against finite differences, and the
// inspection's verdict on constructed crossings (centred and aligned; a level platform through
// a rolled gate, which touches a bar).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "finite_difference.h"
#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"
#include "talon/opt/problem.h"

namespace talon::opt {
namespace {

scene::Scene gateScene() {
  return scene::loadScene(std::string(TALON_SOURCE_DIR) + "/config/scenes/gate.yaml");
}

scene::ConditionSampler sampler(const scene::Scene& scene, const robot::RobotParams& robot) {
  return scene::ConditionSampler(scene, robot.platform.collision_radius_m + 0.03,
                                 robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06);
}

/// Settings with only the gate term @p term weighted (and nothing else in J).
OptimizerSettings only(Term term) {
  OptimizerSettings all = loadOptimizerSettings(defaultOptimizerPath());
  OptimizerSettings s = all;
  s.energy_weight = 0.0;
  s.time_weight = 0.0;
  PenaltyWeights zero;
  zero.speed = zero.thrust = zero.tilt = zero.body_rate = zero.arm_feasibility = zero.servo_rate =
      zero.platform_collision = zero.arm_collision = zero.ground = zero.ee_penetration = 0.0;
  s.weights = zero;
  s.gate.position_weight = term == Term::kGatePosition ? all.gate.position_weight : 0.0;
  s.gate.orientation_weight = term == Term::kGateOrientation ? all.gate.orientation_weight : 0.0;
  s.gate.clearance_weight = term == Term::kGateClearance ? all.gate.clearance_weight : 0.0;
  return s;
}

class GateGradient : public ::testing::TestWithParam<Term> {};

TEST_P(GateGradient, MatchesFiniteDifferencesWhereActive) {
  const Term term = GetParam();
  const robot::RobotParams robot;
  const scene::Scene scene = gateScene();
  const ProblemModel problem(robot, scene, only(term));
  const ProblemModel full(robot, scene, loadOptimizerSettings(defaultOptimizerPath()));
  const init::HeuristicInitializer heuristic(robot, scene, init::HeuristicSettings{},
                                             problem.layout());
  Workspace ws(problem), full_ws(full);
  Rng rng(77 + static_cast<int>(term));
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 6; ++trial) {
    const scene::Condition c = sampler(scene, robot).sample(9, trial);
    const Endpoints e = problem.endpoints(c);
    const init::HeuristicResult h = heuristic.initialize(e.start_W, e.end_W, c.task);
    ASSERT_TRUE(h.ok) << h.message;
    // Around the heuristic: waypoints moved by up to 15 cm (the crossing into the bars),
    // durations scaled.
    VecX z = h.z;
    const traj::ZLayout layout = problem.layout();
    const double spread = rng.uniform(0.0, 0.15);
    for (int k = 0; k < layout.waypointEntries(); ++k)
      z[k] += spread * rng.normal() * (layout.isPlatform(k) ? 1.0 : 0.2);
    for (int i = 0; i < layout.pieces(); ++i)
      layout.duration(z, i) *= std::exp(0.2 * rng.normal());
    const VecX x = problem.variablesFromZ(z);
    VecX grad;
    const double value = problem.evaluate(c, x, &grad, ws);
    if (!(ws.terms()[static_cast<int>(term)] > 0.0)) continue;
    full.evaluate(c, x, nullptr, full_ws);
    EXPECT_NEAR(value, full_ws.terms()[static_cast<int>(term)], 1e-9 * std::max(1.0, value));
    const double err = test::bestRelativeError(
        [&](const VecX& y) { return problem.evaluate(c, y, nullptr, ws); }, x, grad);
    EXPECT_LE(err, test::kFdRelTol) << termName(term) << " value " << value << " trial " << trial;
    ++checked;
  }
  EXPECT_GE(checked, 3) << termName(term) << " was rarely active";
}

INSTANTIATE_TEST_SUITE_P(GateTerms, GateGradient,
                         ::testing::Values(Term::kGatePosition, Term::kGateOrientation,
                                           Term::kGateClearance),
                         [](const ::testing::TestParamInfo<Term>& info) {
                           return std::string(termName(info.param));
                         });

/// A straight, level crossing at constant speed: the platform on the gate's centre line at
/// the crossing point (level gate) with the arm at home, and what the inspection says of it
/// for a gate at @p roll_deg.
TrajectoryReport straightCrossing(double roll_deg, double lift_m) {
  const robot::RobotParams robot;
  const scene::Scene scene = gateScene();
  const ProblemModel model(robot, scene, loadOptimizerSettings(defaultOptimizerPath()));
  const traj::ZLayout layout = model.layout();
  const double up = -robot::foldedProfileMidZ(robot) + lift_m;
  scene::Condition c = scene::Condition::of(Vec3(-2.0, 0.0, up), Vec3(2.0, 0.0, up), VecX(2));
  c.task << deg2rad(roll_deg), 0.0;
  // Waypoints evenly along x; the grasp waypoint g at the crossing (x = 0).
  VecX z(layout.size());
  const int m = layout.pieces(), g = layout.graspWaypoint();
  for (int k = 1; k < m; ++k) {
    const double x = k <= g ? -2.0 + 2.0 * k / g : 2.0 * (k - g) / (m - g);
    layout.platform(z, k - 1) = scene.localToWorld(Vec3(x, 0.0, up));
    layout.endEffector(z, k - 1) = robot.delta.home_D_m;
  }
  for (int i = 0; i < m; ++i)
    layout.duration(z, i) = (i < g ? 2.0 / g : 2.0 / (m - g)) / 1.2;
  return inspect(model, c, z);
}

TEST(GateInspection, AlignedCentredCrossingClearsAndARolledGateIsHit) {
  const TrajectoryReport level = straightCrossing(0.0, 0.0);
  const CheckResult* clear = level.check("gate_clearance_m");
  ASSERT_NE(clear, nullptr);
  // 4 cm on each side of the folded profile; the level platform is aligned with a level gate.
  EXPECT_GT(clear->value, 0.02);
  EXPECT_LT(clear->value, 0.05);
  EXPECT_TRUE(clear->passed);
  EXPECT_LT(level.check("gate_thrust_axis_deg")->value, 1.0);
  EXPECT_LT(level.check("gate_position_m")->value, 1e-9);
  // The same flight through a gate rolled by 25 deg touches a bar, and the thrust axis is 25
  // deg off; the verdict names the collision.
  const TrajectoryReport rolled = straightCrossing(25.0, 0.0);
  EXPECT_LT(rolled.check("gate_clearance_m")->value, 0.0);
  EXPECT_FALSE(rolled.check("gate_clearance_m")->passed);
  EXPECT_NEAR(rolled.check("gate_thrust_axis_deg")->value, 25.0, 1.0);
  EXPECT_FALSE(rolled.usable);
  // Lifted by 6 cm through the level gate: the rotors hit the top bar.
  const TrajectoryReport high = straightCrossing(0.0, 0.06);
  EXPECT_LT(high.check("gate_clearance_m")->value, 0.0);
  EXPECT_FALSE(high.usable);
}

TEST(GateTerms, GraspTermsAreNotRegisteredForTheGateNorGateTermsForTheGrasp) {
  const robot::RobotParams robot;
  const OptimizerSettings s = loadOptimizerSettings(defaultOptimizerPath());
  const ProblemModel gate(robot, gateScene(), s);
  const ProblemModel grasp(robot, scene::loadScene(scene::defaultScenePath()), s);
  auto categories = [](const ProblemModel& m) {
    std::vector<Term> out;
    for (const auto& t : m.graspTerms())
      out.push_back(t->category());
    for (const auto& t : m.sampledTerms())
      out.push_back(t->category());
    return out;
  };
  const std::vector<Term> g = categories(gate), p = categories(grasp);
  auto has = [](const std::vector<Term>& v, Term t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  EXPECT_TRUE(has(g, Term::kGatePosition) && has(g, Term::kGateClearance));
  EXPECT_FALSE(has(g, Term::kGraspPosition) || has(g, Term::kGraspVelocity) ||
               has(g, Term::kGraspOrientation));
  // No object terms: the gate scene has no object.
  for (const auto& t : gate.sampledTerms())
    for (const CheckSpec& spec : t->checks(UsableCriteria{}))
      EXPECT_NE(spec.key, "ee_object_clearance_m");
  EXPECT_FALSE(has(p, Term::kGatePosition) || has(p, Term::kGateClearance));
  EXPECT_TRUE(has(p, Term::kGraspPosition));
}

}  // namespace
}  // namespace talon::opt
