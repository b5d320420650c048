#include "talon/robot/robot_params.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "talon/core/error.h"
#include "temp_dir.h"

namespace talon::robot {
namespace {

std::string writeTemp(const std::string& text) {
  static const test::TempDir dir;  // unique per process, removed at exit
  static int count = 0;
  return dir.write("f" + std::to_string(count++) + ".yaml", text);
}

TEST(RobotParams, DefaultFileMatchesStructDefaults) {
  const RobotParams file = loadRobotParams(defaultRobotPath());
  const RobotParams defaults;
  EXPECT_DOUBLE_EQ(file.platform.mass_kg, defaults.platform.mass_kg);
  EXPECT_EQ(file.platform.p_B_D_m, defaults.platform.p_B_D_m);
  EXPECT_DOUBLE_EQ(file.delta.base_radius_m, defaults.delta.base_radius_m);
  EXPECT_DOUBLE_EQ(file.delta.forearm_m, defaults.delta.forearm_m);
  EXPECT_NEAR(file.delta.joint_min_rad, defaults.delta.joint_min_rad, 1e-15);
  EXPECT_NEAR(file.delta.joint_max_rad, defaults.delta.joint_max_rad, 1e-15);
  EXPECT_NEAR(file.limits.tilt_max_rad, deg2rad(45.0), 1e-15);
  EXPECT_DOUBLE_EQ(file.rotors.thrust_max_n, 12.0);
  EXPECT_DOUBLE_EQ(file.limits.thrust_acc_max_m_s2, 15.0);
  EXPECT_NO_THROW(defaults.validate());
}

TEST(RobotParams, BadFilesNameFileAndField) {
  const std::string negative = writeTemp("delta:\n  upper_arm_m: -0.1\n");
  try {
    loadRobotParams(negative);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), negative + ": delta.upper_arm_m: must be > 0 (got -0.1)");
  }
  const std::string typo = writeTemp("platform:\n  mass: 2\n");
  try {
    loadRobotParams(typo);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), typo + ": platform.mass: unknown field");
  }
  const std::string limits = writeTemp("delta:\n  joint_min_deg: 100\n");
  EXPECT_THROW(loadRobotParams(limits), ConfigError);
  const std::string malformed = writeTemp("delta: [1, 2\n");
  EXPECT_THROW(loadRobotParams(malformed), ConfigError);
  for (const auto& f : {negative, typo, limits, malformed})
    std::remove(f.c_str());
}

}  // namespace
}  // namespace talon::robot
