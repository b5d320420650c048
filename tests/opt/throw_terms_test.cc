// The throw task's terms (terms_throw.cc): every gradient against finite differences around
// the heuristic, and the landing and entry measures against a closed-form ballistic flight.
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

scene::Scene throwScene() {
  return scene::loadScene(std::string(TALON_SOURCE_DIR) + "/config/scenes/throw.yaml");
}

OptimizerSettings throwSettings() {
  return loadOptimizerSettings(std::string(TALON_SOURCE_DIR) + "/config/throw/optimizer.yaml");
}

/// Settings with only the throw term @p term weighted (and nothing else in J).
OptimizerSettings only(Term term) {
  const OptimizerSettings all = throwSettings();
  OptimizerSettings s = all;
  s.energy_weight = 0.0;
  s.time_weight = 0.0;
  PenaltyWeights zero;
  zero.speed = zero.thrust = zero.tilt = zero.body_rate = zero.arm_feasibility = zero.servo_rate =
      zero.platform_collision = zero.arm_collision = zero.ground = zero.ee_penetration = 0.0;
  s.weights = zero;
  s.basket.landing_weight = term == Term::kThrowLanding ? all.basket.landing_weight : 0.0;
  s.basket.entry_weight = term == Term::kThrowEntry ? all.basket.entry_weight : 0.0;
  s.basket.clearance_weight = term == Term::kBasketClearance ? all.basket.clearance_weight : 0.0;
  return s;
}

class ThrowGradient : public ::testing::TestWithParam<Term> {};

TEST_P(ThrowGradient, MatchesFiniteDifferencesWhereActive) {
  const Term term = GetParam();
  const robot::RobotParams robot;
  const scene::Scene scene = throwScene();
  const ProblemModel problem(robot, scene, only(term));
  const ProblemModel full(robot, scene, throwSettings());
  const init::HeuristicInitializer heuristic(robot, scene, init::HeuristicSettings{},
                                             problem.layout());
  const scene::ConditionSampler sampler(scene, robot.platform.collision_radius_m + 0.03,
                                        robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06);
  Workspace ws(problem), full_ws(full);
  Rng rng(91 + static_cast<int>(term));
  int checked = 0;
  for (int trial = 0; trial < 300 && checked < 6; ++trial) {
    const scene::Condition c = sampler.sample(9, trial);
    const Endpoints e = problem.endpoints(c);
    const init::HeuristicResult h = heuristic.initialize(e.start_W, e.end_W, c.task);
    ASSERT_TRUE(h.ok) << h.message;
    VecX z = h.z;
    const traj::ZLayout layout = problem.layout();
    // The clearance term needs the robot down at the basket: some trials lower the release.
    const double spread = rng.uniform(0.0, 0.3);
    const double drop = term == Term::kBasketClearance ? rng.uniform(0.6, 1.2) : 0.0;
    for (int k = 0; k < layout.waypointEntries(); ++k)
      z[k] += spread * rng.normal() * (layout.isPlatform(k) ? 1.0 : 0.2);
    for (int w = 0; w < layout.pieces() - 1; ++w)
      layout.platform(z, w).z() -= drop;
    for (int i = 0; i < layout.pieces(); ++i)
      layout.duration(z, i) *= std::exp(0.3 * rng.normal());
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

INSTANTIATE_TEST_SUITE_P(ThrowTerms, ThrowGradient,
                         ::testing::Values(Term::kThrowLanding, Term::kThrowEntry,
                                           Term::kBasketClearance),
                         [](const ::testing::TestParamInfo<Term>& info) {
                           return std::string(termName(info.param));
                         });

// The measures of a release state built by hand: a ball released 1 m above the aim's height
// with 2 m/s horizontally and no vertical speed falls for sqrt(2 / g) s, lands 2 sqrt(2 / g) m
// ahead, and descends at atan(sqrt(2 g) / 2) through the plane.
TEST(ThrowTerms, LandingAndEntryMatchTheClosedFormFlight) {
  const robot::RobotParams robot;
  const scene::Scene scene = throwScene();
  const ProblemModel model(robot, scene, throwSettings());
  scene::Condition c;
  c.task = VecX::Zero(2);
  const Vec3 aim = scene.basketPose(c).aim(scene.basket.ball_radius_m);
  const double g = robot.platform.gravity_m_s2;
  const double fall = std::sqrt(2.0 / g);
  GraspState s;
  s.condition = &c;
  s.ee.p_W = aim + Vec3(-2.0 * fall - 0.1, 0.0, 1.0);  // lands 0.1 m short
  s.ee.v_W = Vec3(2.0, 0.0, 0.0);
  int seen = 0;
  for (const auto& term : model.graspTerms()) {
    if (term->category() == Term::kThrowLanding) {
      EXPECT_NEAR(term->measure(s), 0.1, 1e-9);
      ++seen;
    } else if (term->category() == Term::kThrowEntry) {
      const double angle = rad2deg(std::atan2(std::sqrt(2.0 * g), 2.0));  // 65.7 deg
      EXPECT_EQ(term->measure(s), 0.0);                                   // steeper than 45 deg
      s.ee.v_W = Vec3(8.0, 0.0, 0.0);  // atan(4.43 / 8) = 29 deg: 16 deg short of 45
      EXPECT_NEAR(term->measure(s),
                  scene.basket.entry_angle_min_deg - rad2deg(std::atan2(std::sqrt(2.0 * g), 8.0)),
                  1e-9);
      EXPECT_GT(angle, scene.basket.entry_angle_min_deg);
      s.ee.v_W = Vec3(2.0, 0.0, 0.0);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 2);
}

}  // namespace
}  // namespace talon::opt
