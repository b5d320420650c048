#include "talon/scene/task.h"

#include <gtest/gtest.h>

#include <cmath>

#include "talon/core/rng.h"
#include "talon/scene/scene.h"

namespace talon::scene {
namespace {

std::string gateFile() {
  return std::string(TALON_SOURCE_DIR) + "/config/scenes/gate.yaml";
}

TEST(OrientedBox, KnownDistancesAndFiniteDifferenceGradients) {
  OrientedBox box{Vec3(1.0, 2.0, 3.0), gateRotation(0.4, -0.3), Vec3(0.1, 0.2, 0.3)};
  // Along each axis of the box, outside and inside.
  for (int k = 0; k < 3; ++k) {
    const Vec3 axis = box.R_W.col(k);
    EXPECT_NEAR(box.signedDistance(box.center_W_m + (box.half_m[k] + 0.05) * axis), 0.05, 1e-12);
    EXPECT_NEAR(box.signedDistance(box.center_W_m - (box.half_m[k] - 0.02) * axis), -0.02, 1e-12);
  }
  // A corner region: the distance to the corner.
  const Vec3 corner = box.center_W_m + box.R_W * box.half_m;
  const Vec3 out = box.R_W * Vec3(0.03, 0.04, 0.0);
  EXPECT_NEAR(box.signedDistance(corner + out), 0.05, 1e-12);
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p = box.center_W_m +
                   Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    Vec3 g;
    box.signedDistance(p, &g);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Vec3 d = Vec3::Zero();
      d[k] = h;
      const double fd = (box.signedDistance(p + d) - box.signedDistance(p - d)) / (2 * h);
      EXPECT_NEAR(g[k], fd, 1e-5) << "trial " << trial << " axis " << k;
    }
  }
}

TEST(Gate, OpeningIsFreeAndFramedOnEverySide) {
  GateSpec spec;
  spec.opening_width_m = 0.5;
  spec.opening_height_m = 0.32;
  const GatePose pose = gatePose(spec, deg2rad(25.0), deg2rad(-10.0));
  auto nearest = [&](const Vec3& p) {
    double d = 1e9;
    for (const OrientedBox& bar : pose.bars)
      d = std::min(d, bar.signedDistance(p));
    return d;
  };
  const Vec3 c = spec.center_W_m;
  // The centre is half the short side from the nearest bar; the opening's edges touch bars.
  EXPECT_NEAR(nearest(c), 0.16, 1e-12);
  EXPECT_NEAR(nearest(c + 0.16 * pose.shortAxis()), 0.0, 1e-12);
  EXPECT_NEAR(nearest(c - 0.25 * pose.longAxis()), 0.0, 1e-12);
  // Inside each bar, and clear beyond the frame along the normal.
  EXPECT_LT(nearest(c + 0.18 * pose.shortAxis()), 0.0);
  EXPECT_LT(nearest(c - 0.27 * pose.longAxis() + 0.1 * pose.shortAxis()), 0.0);
  // Beyond the frame the nearest point is the inner edge of the top or bottom bar.
  EXPECT_NEAR(nearest(c + 0.5 * pose.normal()), std::hypot(0.5 - 0.02, 0.16), 1e-12);
  // The frame is orthonormal and roll turns the long axis about the normal.
  EXPECT_LE((pose.R_WG.transpose() * pose.R_WG - Mat3::Identity()).norm(), 1e-12);
  const GatePose rolled = gatePose(spec, deg2rad(30.0), 0.0);
  EXPECT_NEAR(rolled.shortAxis().dot(Vec3::UnitZ()), std::cos(deg2rad(30.0)), 1e-12);
  EXPECT_NEAR(rolled.normal().dot(Vec3::UnitX()), 1.0, 1e-12);
}

TEST(Gate, SceneFileGivesEightEntryConditionsInItsRanges) {
  const Scene s = loadScene(gateFile());
  EXPECT_EQ(s.task, TaskKind::kGate);
  EXPECT_FALSE(s.hasObject());
  EXPECT_EQ(s.conditionSize(), 8);
  EXPECT_EQ(s.keyPoint(), s.gate.center_W_m);
  const ConditionSampler sampler(s, 0.25, Vec3(0.0, 0.0, -0.19), 0.06);
  double roll_lo = 1e9, roll_hi = -1e9;
  for (int k = 0; k < 300; ++k) {
    const Condition c = sampler.sample(3, k);
    ASSERT_EQ(c.size(), 8);
    EXPECT_EQ(Condition::fromVector(c.vector()).vector(), c.vector());
    EXPECT_EQ(s.taskConditionProblem(c, 0.25), "");
    roll_lo = std::min(roll_lo, rad2deg(c.task[0]));
    roll_hi = std::max(roll_hi, rad2deg(c.task[0]));
    EXPECT_GE(rad2deg(c.task[1]), s.gate.pitch_min_deg);
    EXPECT_LE(rad2deg(c.task[1]), s.gate.pitch_max_deg);
    EXPECT_LT(c.start_local_m.x(), 0.0);
    EXPECT_GT(c.end_local_m.x(), 0.0);
  }
  EXPECT_LT(roll_lo, s.gate.roll_min_deg + 3.0);
  EXPECT_GT(roll_hi, s.gate.roll_max_deg - 3.0);
  // Refused: the wrong count, a roll outside the range, a start on a bar.
  Condition c = sampler.sample(3, 0);
  Condition short_c = c;
  short_c.task.resize(0);
  EXPECT_NE(s.taskConditionProblem(short_c, 0.25).find("8 entries"), std::string::npos);
  Condition tilted = c;
  tilted.task[0] = deg2rad(s.gate.roll_max_deg + 5.0);
  EXPECT_NE(s.taskConditionProblem(tilted, 0.25).find("roll"), std::string::npos);
  Condition on_bar = c;
  on_bar.start_local_m = s.worldToLocal(s.gatePose(c).bars[0].center_W_m);
  EXPECT_NE(s.taskConditionProblem(on_bar, 0.25).find("the start is within"), std::string::npos)
      << s.taskConditionProblem(on_bar, 0.25);
  Condition end_on_bar = c;
  end_on_bar.end_local_m = on_bar.start_local_m;
  EXPECT_NE(s.taskConditionProblem(end_on_bar, 0.25).find("the end is within"), std::string::npos);
  Condition pitched = c;
  pitched.task[1] = deg2rad(s.gate.pitch_min_deg - 1.0);
  EXPECT_NE(s.taskConditionProblem(pitched, 0.25).find("pitch"), std::string::npos);
}

TEST(Gate, GraspSceneConditionsHaveNoTaskEntries) {
  const Scene s = loadScene(defaultScenePath());
  EXPECT_EQ(s.conditionSize(), 6);
  EXPECT_EQ(s.keyPoint(), s.graspPoint());
  Condition c;
  EXPECT_EQ(s.taskConditionProblem(c, 0.25), "");
  c.task = VecX::Zero(2);
  EXPECT_NE(s.taskConditionProblem(c, 0.25), "");
}

}  // namespace
}  // namespace talon::scene
