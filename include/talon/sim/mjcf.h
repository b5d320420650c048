/// @file
/// The MJCF model of the aerial manipulator in its scene, generated from the robot and scene
/// configs: a free platform with four rotor sites; the delta arm as a real closed chain (three
/// servo-driven upper arms, each forearm a two-rod parallelogram on ball joints, the end plate
/// a separate free body closed by `connect` equalities, as MuJoCo 2.2 needs free joints at the
/// top level); a two-finger gripper on the end plate; ground, tables and obstacles; the object
/// as a free box. The chain is built at joint angles 0 (closed form FK) and the servos bring
/// the arm home during the settle phase.
#pragma once

#include <string>

#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/sim/settings.h"

namespace talon::sim {

/// Masses of the simulated arm parts [kg]; the platform gets the rest of the robot's mass.
struct ArmMasses {
  double upper_arm = 0.02;  ///< each upper arm
  double rod = 0.006;       ///< each forearm rod (six)
  double plate = 0.03;      ///< end plate
  double finger = 0.02;     ///< each finger
  /// Total simulated arm and gripper mass.
  double total() const { return 3 * upper_arm + 6 * rod + plate + 2 * finger; }
};

/// Half spacing of the two rods of a forearm parallelogram, along the arm's tangent [m].
constexpr double kRodHalfSpacing = 0.015;

/// The MJCF text. The platform starts at @p start_W (level), the object at its nominal pose.
std::string buildMjcf(const robot::RobotParams& robot, const scene::Scene& scene,
                      const SimSettings& settings, const Vec3& start_W,
                      const ArmMasses& masses = {});

}  // namespace talon::sim
