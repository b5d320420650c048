// Robot files (config/robot.yaml): talon::robot::loadRobotParams. A robot that loads must give
// a working delta arm: inverse kinematics of the home position and forward kinematics back.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/robot_params.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "robot.yaml");
  try {
    const talon::robot::RobotParams robot = talon::robot::loadRobotParams(path);
    const talon::robot::DeltaArm arm(robot.delta);
    const auto ik = arm.inverse(robot.delta.home_D_m);
    (void)arm.forward(ik.joints_rad);
  } catch (const talon::InputError&) {
  }
  return 0;
}
