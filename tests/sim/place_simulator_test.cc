// The place task in the simulator: the box starts held between the pads and leaves them at
// t_g; constructed flights name its events. Released at the release point above the collection
// box's floor, it comes to rest upright on its target; released beside the box, it lands on the
// ground: misplaced.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rest_to_rest.h"
#include "talon/deploy/session.h"
#include "talon/sim/report.h"
#include "talon/sim/simulator.h"

namespace talon::sim {
namespace {

class PlaceSimulatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new deploy::Session(deploy::SessionFiles::forTask(scene::TaskKind::kPlace));
  }
  static void TearDownTestSuite() { delete session_; }

  static const scene::Scene& scene() { return session_->pipeline().scene(); }
  static const robot::RobotParams& robot() { return session_->pipeline().robot(); }

  /// A hover of @p seconds with the end effector (arm at home) at @p ee_W, the gripper opening
  /// at @p release_s.
  static Reference hover(const Vec3& ee_W, double seconds, double release_s) {
    const Vec3 p = ee_W - robot().platform.p_B_D_m - robot().delta.home_D_m;
    return test::restToRest(p, p, seconds, session_->referenceRateHz(), robot().delta.home_D_m,
                            release_s);
  }

  static inline deploy::Session* session_ = nullptr;
};

TEST_F(PlaceSimulatorTest, ReleasedAtTheReleasePointTheBoxRestsOnItsTarget) {
  ASSERT_EQ(scene().task, scene::TaskKind::kPlace);
  std::vector<LogRow> log;
  RunOptions options;
  options.log = &log;
  const Outcome o =
      session_->simulator().run(hover(scene().graspPoint(), 1.5, 0.5), VecX(), 3, options);
  EXPECT_TRUE(o.complete()) << outcomeLine(o);
  EXPECT_EQ(o.failure, Failure::kNone);
  EXPECT_TRUE(o.events[kReleaseEvent]);
  EXPECT_TRUE(o.events[kPlacedEvent]);
  EXPECT_NEAR(o.touch_time_s, 0.5, 0.1);  // off the pads soon after the gripper opens
  EXPECT_GE(o.place_offset_m, 0.0);
  EXPECT_LT(o.place_offset_m, 0.02);  // it fell 3 cm straight down
  // Held with its grasp point at the end effector until t_g; at the end on the crate's floor.
  ASSERT_FALSE(log.empty());
  const double below = 0.5 * scene().object.size_m.z() - scene().grasp.depth_m;
  for (const LogRow& r : log) {
    if (r.t > 0.0 && r.t < 0.45) {
      EXPECT_LT((r.object_W + Vec3(0, 0, below) - r.ee_W).norm(), 0.02) << r.t;
    }
  }
  EXPECT_NEAR(log.back().object_W.z(), scene().object.center_W_m.z(), 0.005);
  // The flight lasted until placed was judged (settle_s after the release).
  EXPECT_GE(o.simulated_s, 0.5 + scene().place.settle_s);
}

TEST_F(PlaceSimulatorTest, ReleasedBesideTheCollectionBoxItIsMisplaced) {
  const Vec3 beside = scene().graspPoint() + Vec3(0.5, 0.0, 0.15);
  const Outcome o = session_->simulator().run(hover(beside, 1.5, 0.5), VecX(), 3);
  EXPECT_FALSE(o.complete()) << outcomeLine(o);
  EXPECT_TRUE(o.events[kReleaseEvent]) << outcomeLine(o);
  EXPECT_FALSE(o.events[kPlacedEvent]);
  EXPECT_EQ(o.failure, Failure::kMisplaced) << outcomeLine(o);
  EXPECT_NE(o.detail.find("not placed"), std::string::npos) << o.detail;
  EXPECT_GT(o.place_offset_m, 0.4);
}

TEST_F(PlaceSimulatorTest, OpeningWithNothingHeldIsNotAReleaseOfTheTask) {
  // The place's own failures are the place's: a contradiction check per task.
  EXPECT_EQ(
      outcomeContradiction(scene::TaskKind::kPlace, {true, false, false}, Failure::kMisplaced), "");
  EXPECT_NE(
      outcomeContradiction(scene::TaskKind::kPlace, {false, false, false}, Failure::kMisplaced),
      "");
  EXPECT_NE(
      outcomeContradiction(scene::TaskKind::kGrasp, {true, false, false}, Failure::kMisplaced), "");
  EXPECT_NE(
      outcomeContradiction(scene::TaskKind::kPlace, {true, false, false}, Failure::kBouncedOut),
      "");
}

}  // namespace
}  // namespace talon::sim
