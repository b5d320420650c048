#include "talon/init/heuristic.h"

#include <gtest/gtest.h>

#include "talon/robot/robot_params.h"

namespace talon::init {
namespace {

TEST(Heuristic, BuildsACollisionFreeInitialization) {
  const robot::RobotParams robot;
  scene::Scene scene = scene::Scene::defaultScene();
  scene.obstacles.push_back(scene::Primitive::cylinder(Vec3(-0.5, 0.0, 1.0), 0.08, 2.0, "post"));
  const HeuristicInitializer h(robot, scene, HeuristicSettings{}, traj::ZLayout{});
  for (int k = 0; k < 50; ++k) {
    const scene::Condition c =
        scene::ConditionSampler(scene, robot.platform.collision_radius_m + 0.03,
                                robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06)
            .sample(11, k);
    const Vec3 start = scene.localToWorld(c.start_local_m), end = scene.localToWorld(c.end_local_m);
    const HeuristicResult r = h.initialize(start, end);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.z.size(), 36);
    EXPECT_TRUE((r.z.tail(6).array() > 0.0).all());
    // The path starts and ends at the endpoints, passes the grasp position, and is free.
    EXPECT_EQ(r.path_W.front(), start);
    EXPECT_EQ(r.path_W.back(), end);
    bool through_grasp = false;
    for (const Vec3& p : r.path_W)
      through_grasp |= (p - h.graspPlatformPosition()).norm() < 1e-12;
    EXPECT_TRUE(through_grasp);
    for (std::size_t i = 0; i + 1 < r.path_W.size(); ++i)
      for (int s = 0; s <= 20; ++s)
        EXPECT_FALSE(h.platformBlocked(r.path_W[i] + (r.path_W[i + 1] - r.path_W[i]) * (s / 20.0)));
    // The grasp waypoint (w_3) has the arm extended over the object.
    const Vec6 w3 = r.z.segment<6>(12);
    EXPECT_LE((w3.head<3>() - h.graspPlatformPosition()).norm(), 1e-12);
    EXPECT_NEAR(w3[5], robot.delta.grasp_extension_m, 1e-12);
    EXPECT_EQ(r.corridor.size(), r.path_W.size() - 1);
  }
}

TEST(Heuristic, TrapezoidalTimesOnAStraightLine) {
  // Without obstacles the path is start -> grasp -> end; the durations add up to the
  // trapezoid's total time over the path length.
  const robot::RobotParams robot;
  scene::Scene scene = scene::Scene::defaultScene();
  scene.tables.clear();
  HeuristicSettings settings;
  const HeuristicInitializer h(robot, scene, settings, traj::ZLayout{});
  const Vec3 grasp = h.graspPlatformPosition();
  const Vec3 start = grasp + Vec3(-1.5, 0, 0), end = grasp + Vec3(1.5, 0, 0);
  const HeuristicResult r = h.initialize(start, end);
  ASSERT_TRUE(r.ok);
  const double length = 3.0, v = settings.speed_m_s, a = settings.acceleration_m_s2;
  const double expected = length / v + v / a;  // cruise reached (v^2 / a < length)
  EXPECT_NEAR(r.z.tail(6).sum(), expected, 1e-9);
}

TEST(Heuristic, BlockedEndpointsFailWithAReason) {
  const robot::RobotParams robot;
  const scene::Scene scene = scene::Scene::defaultScene();
  const HeuristicInitializer h(robot, scene, HeuristicSettings{}, traj::ZLayout{});
  const HeuristicResult inside = h.initialize(Vec3(0.0, 0.0, 0.6), Vec3(1.5, 0, 1.3));
  EXPECT_FALSE(inside.ok);
  EXPECT_NE(inside.message.find("start is inside an obstacle"), std::string::npos);
  const HeuristicResult nan = h.initialize(Vec3(NAN, 0, 1), Vec3(1.5, 0, 1.3));
  EXPECT_FALSE(nan.ok);
  // A grasp point under a low ceiling is unreachable for the platform.
  scene::Scene low = scene;
  low.obstacles.push_back(scene::Primitive::box(Vec3(0, 0, 1.05), Vec3(1.0, 1.0, 0.1), "ceiling"));
  const HeuristicInitializer hl(robot, low, HeuristicSettings{}, traj::ZLayout{});
  const HeuristicResult r = hl.initialize(Vec3(-1.5, 0, 1.3), Vec3(1.5, 0, 1.3));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("grasp point is unreachable"), std::string::npos);
}

TEST(Heuristic, GateCrossesAlongTheNormalThroughTheCrossingPoint) {
  const robot::RobotParams robot;
  const scene::Scene scene =
      scene::loadScene(std::string(TALON_SOURCE_DIR) + "/config/scenes/gate.yaml");
  const traj::ZLayout layout;
  const HeuristicInitializer h(robot, scene, HeuristicSettings{}, layout);
  const scene::ConditionSampler sampler(scene, robot.platform.collision_radius_m + 0.03,
                                        robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06);
  for (int k = 0; k < 30; ++k) {
    const scene::Condition c = sampler.sample(4, k);
    const HeuristicResult r = h.initialize(scene.localToWorld(c.start_local_m),
                                           scene.localToWorld(c.end_local_m), c.task);
    ASSERT_TRUE(r.ok) << r.message;
    const scene::GatePose pose = scene.gatePose(c);
    // Independent of GatePose::crossingPoint: the centre raised along the short axis.
    const Vec3 cross = scene.gate.center_W_m - robot::foldedProfileMidZ(robot) * pose.shortAxis();
    // The key waypoint is the crossing point with the arm at home; the waypoints before it are
    // on the near side of the gate, those after it beyond.
    EXPECT_LT((layout.platform(r.z, layout.graspWaypoint() - 1) - cross).norm(), 1e-12);
    for (int i = 0; i < layout.waypoints(); ++i) {
      EXPECT_EQ(Vec3(layout.endEffector(r.z, i)), robot.delta.home_D_m);
      const double side = (layout.platform(r.z, i) - cross).dot(pose.normal());
      if (i + 1 < layout.graspWaypoint()) {
        EXPECT_LT(side, 0.0) << i;
      }
      if (i + 1 > layout.graspWaypoint()) {
        EXPECT_GT(side, 0.0) << i;
      }
    }
    // The path runs along the normal through the crossing point.
    bool along = false;
    for (std::size_t i = 0; i + 2 < r.path_W.size(); ++i)
      along |= (r.path_W[i + 1] - cross).norm() < 1e-12 &&
               (r.path_W[i + 2] - r.path_W[i] -
                2.0 * HeuristicSettings{}.gate_approach_m * pose.normal())
                       .norm() < 1e-9;
    EXPECT_TRUE(along) << k;
  }
  // A gate condition without its roll and pitch, and a roll beyond the scene's range.
  const scene::Condition c = sampler.sample(4, 0);
  const Vec3 s = scene.localToWorld(c.start_local_m), e = scene.localToWorld(c.end_local_m);
  EXPECT_FALSE(h.initialize(s, e).ok);
  EXPECT_FALSE(h.initialize(s, e, Vec2(deg2rad(80.0), 0.0)).ok);
}

}  // namespace
}  // namespace talon::init
