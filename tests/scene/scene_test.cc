#include "talon/scene/scene.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "talon/core/error.h"

namespace talon::scene {
namespace {

/// A fresh temporary file (ctest runs test cases of this file in parallel).
std::string writeTemp(const std::string& text) {
  char name[] = "/tmp/talon_scene_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  close(fd);
  std::ofstream(name) << text;
  return name;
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
  EXPECT_EQ(s.conditions.start_min_m, Vec3(-2.0, -0.6, 0.2));
  EXPECT_EQ(s.conditions.end_max_m, Vec3(2.0, 0.6, 0.8));
  const Vec3 local(0.3, -0.2, 0.5);
  EXPECT_LE((s.worldToLocal(s.localToWorld(local)) - local).norm(), 1e-15);
}

TEST(Scene, SamplerStaysInRangeAndIsReproducible) {
  const Scene s = Scene::defaultScene();
  for (int k = 0; k < 500; ++k) {
    const Condition c = sampleCondition(s.conditions, 3, k);
    EXPECT_TRUE((c.start_local_m.array() >= s.conditions.start_min_m.array()).all());
    EXPECT_TRUE((c.start_local_m.array() <= s.conditions.start_max_m.array()).all());
    EXPECT_TRUE((c.end_local_m.array() >= s.conditions.end_min_m.array()).all());
    EXPECT_TRUE((c.end_local_m.array() <= s.conditions.end_max_m.array()).all());
  }
  EXPECT_EQ(sampleCondition(s.conditions, 3, 17).vector(),
            sampleCondition(s.conditions, 3, 17).vector());
  EXPECT_NE(sampleCondition(s.conditions, 3, 17).vector(),
            sampleCondition(s.conditions, 4, 17).vector());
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

TEST(Scene, ObstaclesLoad) {
  const Scene s = loadScene(writeTemp(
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
