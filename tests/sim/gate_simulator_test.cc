// The gate task in the simulator: its bars are the planner's geometry posed by the condition,
// a planned crossing is flown clear, and constructed flights name the gate's failures (a level
// platform through a rolled gate touches a bar; a flight beside the opening, or one that stops
// short of the gate, misses it).
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "rest_to_rest.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/deploy/session.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/report.h"
#include "talon/sim/simulator.h"

namespace talon::sim {
namespace {

class GateSimulatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new deploy::Session(deploy::SessionFiles::forTask(scene::TaskKind::kGate));
  }
  static void TearDownTestSuite() { delete session_; }

  static const scene::Scene& scene() { return session_->pipeline().scene(); }
  static const robot::RobotParams& robot() { return session_->pipeline().robot(); }

  /// A rest-to-rest flight from @p a to @p b (world) over @p seconds (a cosine profile in time),
  /// the arm at home.
  static Reference straight(const Vec3& a, const Vec3& b, double seconds) {
    return test::restToRest(a, b, seconds, session_->referenceRateHz(), robot().delta.home_D_m,
                            0.5 * seconds);
  }
  /// A flight along the gate's normal through @p through (world), 1.5 m each side.
  static Reference along(const scene::GatePose& gate, const Vec3& through) {
    return straight(through - 1.5 * gate.normal(), through + 1.5 * gate.normal(), 3.0);
  }
  static VecX entries(double roll_deg, double pitch_deg) {
    return (VecX(2) << deg2rad(roll_deg), deg2rad(pitch_deg)).finished();
  }
  static scene::GatePose pose(const VecX& task) {
    scene::Condition c;
    c.task = task;
    return scene().gatePose(c);
  }

  static inline deploy::Session* session_ = nullptr;
};

// One geometry: the bars the simulator flies against are the planner's (scene::gatePose) for the
// rollout's condition, not the gate's upright pose the model was compiled with.
TEST_F(GateSimulatorTest, TheBarsAreThePlannersGeometryPosedByTheCondition) {
  const VecX task = entries(22.0, -11.0);
  const scene::GatePose gate = pose(task);
  double worst_p = 1.0, worst_R = 1.0;
  bool seen = false;
  RunOptions options;
  options.observer = [&](const mjModel_* m, const mjData_* d, double) {
    if (seen) return;
    seen = true;
    worst_p = worst_R = 0.0;
    for (int i = 0; i < 4; ++i) {
      const int g = mj_name2id(m, mjOBJ_GEOM, ("gate_bar" + std::to_string(i)).c_str());
      ASSERT_GE(g, 0);
      const Vec3 p(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
      const Vec3 half(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
      worst_p = std::max(
          {worst_p, (p - gate.bars[i].center_W_m).norm(), (half - gate.bars[i].half_m).norm()});
      worst_R = std::max(worst_R, (Mat3(R) - gate.bars[i].R_W).norm());
    }
  };
  const Vec3 away = gate.center_W_m - 1.5 * gate.normal();
  session_->simulator().run(straight(away, away, 0.5), task, 1, options);
  ASSERT_TRUE(seen);
  EXPECT_LE(worst_p, 1e-9);
  EXPECT_LE(worst_R, 1e-9);
}

// The Online prior's optimized crossings fly clear of the bars, crossing the gate's plane near
// t_g.
TEST_F(GateSimulatorTest, PlannedCrossingsAreFlownClear) {
  Rng rng(5);
  for (int k = 0; k < 3; ++k) {
    const scene::Condition c = scene::drawCondition(scene(), rng);
    const planner::PlanResult plan = session_->plan(c, deploy::InitSpec::prior());
    ASSERT_TRUE(plan.planned()) << k;
    ASSERT_TRUE(plan.passed()) << k;
    const Outcome o = session_->fly(plan, 1);
    EXPECT_EQ(o.task, scene::TaskKind::kGate);
    EXPECT_TRUE(o.complete()) << k << ": " << outcomeLine(o);
    EXPECT_TRUE(o.events[kCrossedEvent] && o.events[kClearEvent]) << k;
    const double t_g = session_->pipeline().model().graspTime(plan.optimization.z);
    EXPECT_NEAR(o.touch_time_s, t_g, 0.05) << k;
    // The bars sensed the robot passing (within 5 cm), never touching it.
    EXPECT_GT(o.gate_clearance_m, 0.0) << k;
    EXPECT_LT(o.gate_clearance_m, kGateSensingM) << k;
  }
}

// A level platform through a gate rolled 30 deg: the opening's short axis is 0.32 m, the level
// platform spans 0.41 m x 0.24 m, about 0.41 m along the rolled short axis: it touches a bar.
TEST_F(GateSimulatorTest, ALevelPlatformThroughARolledGateHitsABar) {
  const VecX task = entries(30.0, 0.0);
  const scene::GatePose gate = pose(task);
  const Outcome o = session_->simulator().run(
      along(gate, gate.crossingPoint(robot::foldedProfileMidZ(robot()))), task, 1);
  EXPECT_EQ(o.failure, Failure::kHitGate) << outcomeLine(o);
  EXPECT_FALSE(o.events[kClearEvent]);
  EXPECT_FALSE(o.complete());
  EXPECT_NE(o.detail.find("gate_bar"), std::string::npos) << o.detail;
  EXPECT_EQ(o.gate_clearance_m, 0.0);
  // The same flight through the upright gate is clear (the crossing point centres the profile).
  const VecX upright = entries(0.0, 0.0);
  const scene::GatePose level = pose(upright);
  const Outcome clear = session_->simulator().run(
      along(level, level.crossingPoint(robot::foldedProfileMidZ(robot()))), upright, 1);
  EXPECT_TRUE(clear.complete()) << outcomeLine(clear);
}

// Beside the opening (0.7 m along the long axis, past the side bar and the rotors) nothing is
// touched, yet the gate is missed; a flight that stops 0.5 m short never crosses its plane.
TEST_F(GateSimulatorTest, AFlightBesideTheGateOrShortOfItMissesIt) {
  const VecX task = entries(0.0, 0.0);
  const scene::GatePose gate = pose(task);
  const Outcome beside = session_->simulator().run(
      along(gate, gate.crossingPoint(robot::foldedProfileMidZ(robot())) + 0.7 * gate.longAxis()),
      task, 1);
  EXPECT_EQ(beside.failure, Failure::kMissedGate) << outcomeLine(beside);
  EXPECT_FALSE(beside.events[kCrossedEvent]);
  EXPECT_NE(beside.detail.find("outside the opening"), std::string::npos) << beside.detail;
  const Vec3 p = gate.crossingPoint(robot::foldedProfileMidZ(robot()));
  const Outcome shy = session_->simulator().run(
      straight(p - 1.5 * gate.normal(), p - 0.5 * gate.normal(), 2.0), task, 1);
  EXPECT_EQ(shy.failure, Failure::kMissedGate) << outcomeLine(shy);
  EXPECT_NE(shy.detail.find("never passed"), std::string::npos) << shy.detail;
}

TEST_F(GateSimulatorTest, TheConditionsTaskEntriesAreRequired) {
  const scene::GatePose gate = pose(entries(0.0, 0.0));
  const Reference r = along(gate, gate.center_W_m);
  EXPECT_THROW(session_->simulator().run(r, 1), InputError);
  EXPECT_THROW(session_->simulator().run(r, VecX::Constant(3, 0.0), 1), InputError);
  EXPECT_THROW(session_->simulator().run(r, entries(std::nan(""), 0.0), 1), InputError);
}

}  // namespace
}  // namespace talon::sim
