#include "talon/scene/scene.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "talon/core/error.h"
#include "temp_dir.h"

namespace talon::scene {
namespace {

/// A fresh temporary file (ctest runs test cases of this file in parallel).
std::string writeTemp(const std::string& text) {
  static const test::TempDir dir;  // unique per process, removed at exit
  static int count = 0;
  return dir.write("f" + std::to_string(count++) + ".yaml", text);
}

TEST(Scene, DefaultFileMatchesTheIssue) {
  const Scene s = loadScene(defaultScenePath());
  ASSERT_EQ(s.tables.size(), 1u);
  EXPECT_NEAR(2 * s.tables[0].half_extents_m.x(), 0.6, 1e-12);
  EXPECT_NEAR(2 * s.tables[0].half_extents_m.y(), 0.6, 1e-12);
  EXPECT_EQ(s.object.size_m, Vec3(0.06, 0.06, 0.08));
  // The object rests on the table and the grasp point is depth below its top.
  EXPECT_NEAR(s.object.center_W_m.z() - 0.5 * s.object.size_m.z(), s.tables[0].topZ(), 1e-12);
  EXPECT_NEAR(s.graspPoint().z(), s.object.center_W_m.z() + 0.04 - s.grasp.depth_m, 1e-12);
  const Vec3 local(0.3, -0.2, 0.5);
  EXPECT_LE((s.worldToLocal(s.localToWorld(local)) - local).norm(), 1e-15);
}

std::string sceneFile(const std::string& name) {
  return std::string(TALON_SOURCE_DIR) + "/config/scenes/" + name;
}

// Clearances of the default robot: platform radius 0.22 + margin 0.03; the end effector at
// home 0.14 m below the platform, with the finger clearance 0.03 + margin.
ConditionSampler defaultSampler(const Scene& s) {
  return ConditionSampler(s, 0.25, Vec3(0.0, 0.0, -0.14), 0.06);
}

// Independent of the sampler's own check: distances to every primitive and the ground.
bool clear(const Scene& s, const Vec3& p_local) {
  const Vec3 p = s.localToWorld(p_local), ee = p + Vec3(0.0, 0.0, -0.14);
  if (p.z() < s.ground_z_m + 0.25 || ee.z() < s.ground_z_m + 0.06) return false;
  std::vector<Primitive> all = s.tables;
  all.insert(all.end(), s.obstacles.begin(), s.obstacles.end());
  all.push_back(s.objectPrimitive());
  for (const Primitive& prim : all)
    if (prim.signedDistance(p) < 0.25 || prim.signedDistance(ee) < 0.06) return false;
  return true;
}

TEST(Scene, LocalFamilyCoversTheLocalRange) {
  const Scene s = loadScene(defaultScenePath());
  ASSERT_EQ(s.conditions.family, scene::ConditionFamily::kLocal);
  const ConditionSampler sampler = defaultSampler(s);
  bool end_behind = false, end_ahead = false;
  for (int k = 0; k < 2000; ++k) {
    const Condition c = sampler.sample(3, k);
    const double ds = c.start_local_m.head<2>().norm(), de = c.end_local_m.head<2>().norm();
    EXPECT_GE(ds, 0.8 - 1e-12);
    EXPECT_LE(ds, 2.5 + 1e-12);
    EXPECT_GE(de, 0.8 - 1e-12);
    EXPECT_LE(de, 2.5 + 1e-12);
    // Behind the grasp point, within 60 deg of the approach direction (+x).
    EXPECT_LE(std::atan2(std::abs(c.start_local_m.y()), -c.start_local_m.x()),
              deg2rad(60.0) + 1e-12);
    for (const Vec3& p : {c.start_local_m, c.end_local_m}) {
      EXPECT_GE(p.z(), -0.4 - 1e-12);
      EXPECT_LE(p.z(), 1.0 + 1e-12);
    }
    end_behind = end_behind || c.end_local_m.x() < -1.0;
    end_ahead = end_ahead || c.end_local_m.x() > 1.0;
  }
  EXPECT_TRUE(end_behind && end_ahead);  // the robot may turn back after the pickup
  EXPECT_EQ(sampler.sample(3, 17).vector(), sampler.sample(3, 17).vector());
  EXPECT_NE(sampler.sample(3, 17).vector(), sampler.sample(4, 17).vector());
}

TEST(Scene, ThroughFamilyStaysInItsBoxes) {
  const Scene s = loadScene(sceneFile("through.yaml"));
  ASSERT_TRUE(s.conditions.through());
  const ConditionSampler sampler = defaultSampler(s);
  for (int k = 0; k < 500; ++k) {
    const Condition c = sampler.sample(3, k);
    EXPECT_TRUE((c.start_local_m.array() >= s.conditions.start_min_m.array()).all());
    EXPECT_TRUE((c.start_local_m.array() <= s.conditions.start_max_m.array()).all());
    EXPECT_TRUE((c.end_local_m.array() >= s.conditions.end_min_m.array()).all());
    EXPECT_TRUE((c.end_local_m.array() <= s.conditions.end_max_m.array()).all());
  }
}

// The sampler never returns a colliding condition; in the cluttered scene it has to reject.
TEST(Scene, SamplerNeverReturnsACollidingCondition) {
  for (const char* name : {"grasp.yaml", "clutter.yaml"}) {
    const Scene s = loadScene(sceneFile(name));
    const ConditionSampler sampler = defaultSampler(s);
    int rejected_total = 0, colliding = 0;
    for (int k = 0; k < 10000; ++k) {
      int rejected = 0;
      const Condition c = sampler.sample(8, k, &rejected);
      rejected_total += rejected;
      colliding += !clear(s, c.start_local_m) || !clear(s, c.end_local_m);
    }
    EXPECT_EQ(colliding, 0) << name;
    if (std::string(name) == "clutter.yaml") {
      EXPECT_GT(rejected_total, 100) << name;
    }
  }
}

TEST(Scene, SamplerRefusesARangeInsideAnObstacle) {
  Scene s = loadScene(defaultScenePath());
  s.obstacles.push_back(Primitive::box(s.graspPoint(), Vec3(20.0, 20.0, 20.0), "everything"));
  EXPECT_THROW(defaultSampler(s).sample(1, 0), InputError);
}

TEST(Scene, BadFilesNameTheField) {
  auto message = [](const std::string& text) {
    try {
      loadScene(writeTemp(text));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("object:\n  size_m: [0.1, -0.1, 0.1]\n").find("object.size_m: must be > 0"),
            std::string::npos);
  EXPECT_NE(message("conditions:\n  family: far\n")
                .find("conditions.family must be local or through (got 'far')"),
            std::string::npos);
  EXPECT_NE(message("obstacles:\n  - {type: cone}\n").find("must be box, cylinder or sphere"),
            std::string::npos);
  EXPECT_NE(message("grasp:\n  o_des_W: [0, 0, 2]\n").find("grasp.o_des_W: must be a unit vector"),
            std::string::npos);
  EXPECT_NE(message("tablez: []\n").find("tablez: unknown field"), std::string::npos);
  EXPECT_NE(message("obstacles:\n  - {type: sphere, radius_m: 0.1, colour: red}\n")
                .find("colour: unknown field"),
            std::string::npos);
  EXPECT_THROW(loadScene("/nonexistent/scene.yaml"), ConfigError);
}

// The default scene's table (a scene file without "tables" has none).
constexpr const char* kTable =
    "tables:\n  - {center_W_m: [0, 0, 0.375], size_m: [0.6, 0.6, 0.75]}\n";

// Stop 31 (issue 22, probes 392-393): an object floating above the table or sunk into it was
// loaded (and the plan then failed without naming the scene); it must rest on a support.
TEST(Scene, TheObjectMustRestOnTheGroundOrATableTop) {
  auto message = [](const std::string& object) {
    try {
      loadScene(writeTemp(std::string(kTable) + "object:\n" + object));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      message("  center_W_m: [0.0, 0.0, 5.0]\n").find("does not rest on the ground or a table"),
      std::string::npos);
  EXPECT_NE(message("  center_W_m: [0.0, 0.0, 0.70]\n").find("the object is inside tables[0]"),
            std::string::npos);
  // Beside the table at table height: not over its top.
  EXPECT_NE(message("  center_W_m: [1.0, 0.0, 0.79]\n").find("does not rest"), std::string::npos);
  // On the ground beside the table, and on the table within the tolerance, it rests.
  EXPECT_EQ(message("  center_W_m: [1.0, 0.0, 0.04]\n"), "");
  EXPECT_EQ(message("  center_W_m: [0.25, -0.2, 0.7905]\n"), "");
}

TEST(Scene, ObstaclesLoad) {
  const Scene s = loadScene(writeTemp(
      std::string(kTable) +
      "obstacles:\n  - {type: cylinder, center_W_m: [1, 0, 1], radius_m: 0.1, height_m: 2}\n"
      "  - {type: sphere, center_W_m: [0, 1, 1], radius_m: 0.2}\n  - {center_W_m: [0, -1, 1], "
      "size_m: [0.2, 0.2, 0.2]}\n"));
  ASSERT_EQ(s.obstacles.size(), 3u);
  EXPECT_EQ(s.obstacles[0].shape, Shape::kCylinder);
  EXPECT_EQ(s.obstacles[1].shape, Shape::kSphere);
  EXPECT_EQ(s.obstacles[2].shape, Shape::kBox);
  EXPECT_NEAR(s.clearance(Vec3(1.5, 0, 1)), 0.4, 1e-12);
}

}  // namespace
}  // namespace talon::scene
