// The moving task (issue 25): the cart carries the box through friction; the object estimate
// and the constant-velocity prediction; receding-horizon replanning keeps the reference
// continuous to the acceleration at every switch, and a late replan leaves the previous
// reference flying.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rest_to_rest.h"
#include "talon/core/rng.h"
#include "talon/deploy/replanner.h"
#include "talon/sim/report.h"

namespace talon::deploy {
namespace {

class MovingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new Session(SessionFiles::forTask(scene::TaskKind::kMoving));
  }
  static void TearDownTestSuite() { delete session_; }
  static const planner::Pipeline& pipeline() { return session_->pipeline(); }
  static const scene::Scene& scene() { return pipeline().scene(); }

  /// Condition @p k of seed 3 at @p speed along its heading.
  static scene::Condition condition(int k, double speed) {
    return movingCondition(pipeline(), 3, k, speed);
  }

  static inline Session* session_ = nullptr;
};

// A hover far from the table while the cart runs at 0.3 m/s and changes once: the box rides
// the cart (it keeps its height, moves with the cart's commanded velocity after the change is
// reached); with the box's friction at 0.05 it cannot follow the change's acceleration (the
// cart's 2 m/s^2 needs mu >= 0.2): it is carried by friction, not moved by the simulator.
TEST_F(MovingTest, TheCartCarriesTheBoxThroughFriction) {
  ASSERT_EQ(scene().task, scene::TaskKind::kMoving);
  const robot::RobotParams& robot = pipeline().robot();
  const Vec3 p(-1.5, 0.0, 1.5);
  const sim::Reference hover =
      test::restToRest(p, p, 2.5, session_->referenceRateHz(), robot.delta.home_D_m, 2.4);
  const Vec3 v0(0.0, 0.3, 0.0);
  sim::MotionChange change;
  change.at_s = 0.5;
  change.speed_factor = 1.3;
  change.turn_rad = deg2rad(20.0);
  const Vec3 v1 = sim::cartVelocity(scene().motion, v0, change, 10.0);
  EXPECT_NEAR(v1.norm(), 0.39, 1e-12);
  EXPECT_NEAR(sim::cartVelocity(scene().motion, v0, change, 0.4).y(), 0.3, 1e-12);
  // The box's velocity over the last second, from its logged centres (a 10 ms difference).
  const auto velocityAfter = [&](const sim::SimSettings& settings, double t_from) {
    const sim::Simulator sim(robot, scene(), settings);
    std::vector<sim::LogRow> log;
    sim::RunOptions o;
    o.log = &log;
    o.motion_change = change;
    VecX entries(2);
    entries << v0.x(), v0.y();
    sim.run(hover, entries, 5, o);
    double worst = 0.0, z_drift = 0.0;
    for (std::size_t i = 1; i < log.size(); ++i) {
      z_drift = std::max(z_drift, std::abs(log[i].object_W.z() - log[0].object_W.z()));
      if (log[i].t < t_from) continue;
      const Vec3 v = (log[i].object_W - log[i - 1].object_W) / (log[i].t - log[i - 1].t);
      worst = std::max(worst, (v - sim::cartVelocity(scene().motion, v0, change, log[i].t)).norm());
    }
    EXPECT_LT(z_drift, 1e-3);  // on the cart throughout
    return worst;
  };
  sim::SimSettings settings = session_->simulator().settings();
  EXPECT_LT(velocityAfter(settings, 1.0), 0.02);
  settings.friction_min = settings.friction_max = 0.05;
  EXPECT_GT(velocityAfter(settings, 0.5), 0.05);
}

// Noisy observations of a constant velocity: the least-squares estimate recovers it, and the
// prediction at a later time lies where the object will be.
TEST_F(MovingTest, TheEstimateRecoversAConstantVelocity) {
  const Vec3 p0(0.2, -0.1, 0.79), v(0.1, 0.35, 0.0);
  Rng rng(4);
  std::vector<sim::ObjectObservation> seen;
  for (int k = 0; k <= 100; ++k) {
    const double t = -0.3 + 0.01 * k;
    seen.push_back({t, p0 + t * v +
                           Vec3(rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3),
                                rng.uniform(-1e-3, 1e-3))});
  }
  const ObjectEstimate e = estimateObject(seen, 0.5, 0.2);
  ASSERT_TRUE(e.ok);
  EXPECT_LT((e.v_W - v).norm(), 0.02);
  EXPECT_EQ(e.v_W.z(), 0.0);
  EXPECT_LT((e.p_W + 1.5 * e.v_W - (p0 + 2.0 * v)).norm(), 0.03);
  EXPECT_FALSE(estimateObject(seen, -0.5, 0.2).ok);  // nothing observed yet
}

// Replanned at 0.3 m/s along a constant velocity: every switch continues the reference in
// position, velocity and acceleration (the samples at the switch and the whole state of the
// plans), and the last plan's predicted grasp point is where the box is at its grasp time.
TEST_F(MovingTest, ReplanningIsContinuousAndPredictsTheGraspPoint) {
  std::vector<sim::LogRow> log;
  sim::RunOptions o;
  o.log = &log;
  const scene::Condition c = condition(0, 0.3);
  const MovingFlight f = flyMoving(*session_, c, 3, false, true, o);
  EXPECT_TRUE(f.outcome.complete()) << sim::outcomeLine(f.outcome);
  ASSERT_GE(f.references.size(), 10u);
  std::vector<const ReplanRecord*> switched;  // one per reference handed over, in order
  for (const ReplanRecord& r : f.records)
    if (r.result == "switched") switched.push_back(&r);
  ASSERT_EQ(switched.size(), f.references.size());
  for (std::size_t i = 1; i < f.references.size(); ++i) {
    const sim::Reference& before = f.references[i - 1].second;
    const sim::Reference& after = f.references[i].second;
    const int k = static_cast<int>(std::lround(switched[i]->switch_s * after.rate_hz));
    ASSERT_LT(k, std::min(before.size(), after.size())) << "switch " << i;
    EXPECT_GT(switched[i]->switch_s, f.references[i].first) << "switched in the past";
    for (int j = 0; j < k; ++j)
      ASSERT_EQ(after.p_b[j], before.p_b[j]) << "switch " << i << " changed the past at " << j;
    EXPECT_LT((after.p_b[k] - before.p_b[k]).norm(), 1e-9) << i;
    EXPECT_LT((after.v_b[k] - before.v_b[k]).norm(), 1e-9) << i;
    EXPECT_LT((after.a_b[k] - before.a_b[k]).norm(), 1e-8) << i;
    EXPECT_LT((after.p_D[k] - before.p_D[k]).norm(), 1e-9) << i;
    EXPECT_LT((after.v_D[k] - before.v_D[k]).norm(), 1e-9) << i;
  }
  const ReplanRecord* last = nullptr;
  for (const ReplanRecord& r : f.records) {
    if (r.result != "switched") continue;
    EXPECT_LT(r.jump_p, 1e-9);
    EXPECT_LT(r.jump_v, 1e-9);
    EXPECT_LT(r.jump_a, 1e-8);
    last = &r;
  }
  ASSERT_NE(last, nullptr);
  // The box's grasp point at the last plan's grasp time (the log's object centre at that time).
  const double lift = 0.5 * scene().object.size_m.z() - scene().grasp.depth_m;
  const sim::LogRow* at = nullptr;
  for (const sim::LogRow& row : log)
    if (row.t <= last->grasp_time_s) at = &row;
  ASSERT_NE(at, nullptr);
  const Vec3 truth = at->object_W + Vec3(0.0, 0.0, lift);
  // The perception profile's fixed error (at most 3 mm per axis) and the estimate's.
  EXPECT_LT((last->grasp_point_W - truth).head<2>().norm(), 0.006);
}

// A deadline no solve can meet: every replan is late and dropped; the first plan flies alone.
TEST_F(MovingTest, ALateReplanKeepsThePreviousReference) {
  const scene::Condition c = condition(1, 0.2);
  const opt::Endpoints ends = pipeline().model().endpoints(c);
  DeploySettings settings = session_->deployed().settings();
  settings.replan_deadline_s = 1e-6;
  RecedingHorizon planner(pipeline(), session_->deployed().candidates(), settings, ends.start_W,
                          ends.end_W, session_->referenceRateHz(), true);
  std::vector<std::pair<double, sim::Reference>> switches;
  sim::RunOptions o;
  o.replanner = &planner;
  o.switches = &switches;
  session_->simulator().run(planner.hover(), c.task, 4, o);
  ASSERT_EQ(switches.size(), 1u);  // the first plan only
  int late = 0;
  for (const ReplanRecord& r : planner.records())
    if (!r.first) {
      EXPECT_EQ(r.result, "late");
      ++late;
    }
  EXPECT_GT(late, 20);
  EXPECT_NEAR(planner.switchTime() + pipeline().layout().graspTime(planner.z()),
              switches.front().second.grasp_time_s, 1e-9);
}

}  // namespace
}  // namespace talon::deploy
