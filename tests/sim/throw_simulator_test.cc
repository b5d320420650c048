// The throw task in the simulator: the ball starts held and leaves at t_g; constructed flights
// name its events. A ball dropped above the basket's centre bounces with the tennis ball's
// restitution and stays in; one dropped beside it misses; one thrown in at 2 m/s across enters
// and bounces out over the far wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rest_to_rest.h"
#include "talon/core/error.h"
#include "talon/deploy/session.h"
#include "talon/sim/report.h"
#include "talon/sim/simulator.h"

namespace talon::sim {
namespace {

class ThrowSimulatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new deploy::Session(deploy::SessionFiles::forTask(scene::TaskKind::kThrow));
  }
  static void TearDownTestSuite() { delete session_; }

  static const scene::Scene& scene() { return session_->pipeline().scene(); }
  static const robot::RobotParams& robot() { return session_->pipeline().robot(); }

  /// From @p a to @p b (platform, world) over @p seconds, a cosine profile in time, the arm at
  /// home, the gripper opening at @p release_s.
  static Reference straight(const Vec3& a, const Vec3& b, double seconds, double release_s) {
    return test::restToRest(a, b, seconds, session_->referenceRateHz(), robot().delta.home_D_m,
                            release_s);
  }
  /// The platform position that holds the ball at @p ball_W (level, arm at home).
  static Vec3 platformFor(const Vec3& ball_W) {
    return ball_W - robot().platform.p_B_D_m - robot().delta.home_D_m;
  }
  static VecX offsets(double x, double y) { return (VecX(2) << x, y).finished(); }

  static inline deploy::Session* session_ = nullptr;
};

// Hovering 1.2 m above the basket's floor and letting go: the ball is held until t_g, falls,
// bounces and stays in the basket. Its restitution off the floor is 0.44, below the 0.73 of
// the contact's damping ratio 0.1 alone: at the 3 ms step the ball sinks about 3 cm into the
// 1.2 cm floor plate and reaches the ground's damped contact under it (docs/DECISIONS.md).
TEST_F(ThrowSimulatorTest, ADropAboveTheCentreBouncesAndStaysIn) {
  const VecX task = offsets(0.1, -0.1);
  scene::Condition c;
  c.task = task;
  const scene::BasketPose basket = scene().basketPose(c);
  const Vec3 ball0 = basket.center_W_m + Vec3(0.0, 0.0, 1.2);
  const Vec3 p = platformFor(ball0);
  std::vector<LogRow> log;
  RunOptions options;
  options.log = &log;
  const Outcome o = session_->simulator().run(straight(p, p, 1.0, 0.5), task, 1, options);
  EXPECT_TRUE(o.complete()) << outcomeLine(o);
  EXPECT_EQ(o.failure, Failure::kNone);
  EXPECT_NEAR(o.touch_time_s, 0.5, 0.06);  // off the pads right after the gripper opens
  // Held until t_g (within 2 cm of the grasp point), then the first fall and rebound.
  const double rest = basket.floor_z_m + scene().basket.ball_radius_m;
  double drop = 0.0, apex = 0.0;
  bool bounced = false;
  for (std::size_t k = 1; k + 1 < log.size(); ++k) {
    const LogRow& r = log[k];
    if (r.t > 0.0 && r.t < 0.45) {
      EXPECT_LT((r.object_W - r.ee_W).norm(), 0.02) << r.t;
    }
    if (r.t > 0.5 && !bounced) drop = std::max(drop, r.object_W.z() - rest);
    if (r.t > 0.5 && r.object_W.z() < log[k - 1].object_W.z() &&
        r.object_W.z() < log[k + 1].object_W.z() && r.object_W.z() < rest + 0.02)
      bounced = true;
    if (bounced) apex = std::max(apex, r.object_W.z() - rest);
    if (bounced && r.object_W.z() < log[k - 1].object_W.z() && apex > 0.1) break;
  }
  ASSERT_TRUE(bounced);
  const double restitution = std::sqrt(apex / drop);
  EXPECT_GT(restitution, 0.35) << apex << " / " << drop;
  EXPECT_LT(restitution, 0.55) << apex << " / " << drop;
}

// Let go 0.6 m beside the basket: released, never inside.
TEST_F(ThrowSimulatorTest, ADropBesideTheBasketMissesIt) {
  const VecX task = offsets(0.0, 0.0);
  const Vec3 p = platformFor(Vec3(0.6, 0.0, 1.2));
  const Outcome o = session_->simulator().run(straight(p, p, 1.0, 0.5), task, 1);
  EXPECT_EQ(o.failure, Failure::kMissedBasket) << outcomeLine(o);
  EXPECT_TRUE(o.events[kReleaseEvent]);
  EXPECT_FALSE(o.events[kEntryEvent]);
  EXPECT_NE(o.detail.find("never was inside"), std::string::npos) << o.detail;
}

// Flying level at 2 m/s at the release, the ball released where it reaches the basket's aim:
// it enters, hits the floor with 2 m/s across, bounces over the far wall and out.
TEST_F(ThrowSimulatorTest, AFastFlatThrowEntersAndBouncesOut) {
  const VecX task = offsets(0.0, 0.0);
  scene::Condition c;
  c.task = task;
  const scene::BasketPose basket = scene().basketPose(c);
  const Vec3 aim = basket.aim(scene().basket.ball_radius_m);
  const double height = 1.0, g = robot().platform.gravity_m_s2, speed = 2.0, seconds = 3.0;
  const double ahead = speed * std::sqrt(2.0 * height / g);
  const Vec3 release = aim + Vec3(-ahead, 0.0, height);
  const double half_length = speed * seconds / M_PI;  // the cosine profile's peak speed
  const Vec3 mid = platformFor(release);
  const Outcome o =
      session_->simulator().run(straight(mid - Vec3(half_length, 0, 0),
                                         mid + Vec3(half_length, 0, 0), seconds, 0.5 * seconds),
                                task, 1);
  EXPECT_TRUE(o.events[kReleaseEvent]) << outcomeLine(o);
  EXPECT_TRUE(o.events[kEntryEvent]) << outcomeLine(o);
  EXPECT_EQ(o.failure, Failure::kBouncedOut) << outcomeLine(o);
  EXPECT_NE(o.detail.find("left the basket"), std::string::npos) << o.detail;
}

TEST_F(ThrowSimulatorTest, TheBasketIsThePlannersGeometryAndEntriesAreRequired) {
  const std::string mjcf = session_->simulator().mjcf();
  EXPECT_NE(mjcf.find("name=\"basket\" mocap=\"true\""), std::string::npos);
  EXPECT_NE(mjcf.find("name=\"object\" type=\"sphere\""), std::string::npos);
  const Vec3 p = platformFor(Vec3(0.6, 0.0, 1.2));
  EXPECT_THROW(session_->simulator().run(straight(p, p, 1.0, 0.5), 1), InputError);
}

}  // namespace
}  // namespace talon::sim
