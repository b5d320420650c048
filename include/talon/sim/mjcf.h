/// @file
/// The MJCF model of the aerial manipulator in its scene, generated from the robot and scene
/// configs: a free platform with four rotor sites; the delta arm as a real closed chain (three
/// servo-driven upper arms, each forearm a two-rod parallelogram on ball joints, the end plate
/// a separate free body closed by `connect` equalities, as MuJoCo 2.2 needs free joints at the
/// top level); a two-finger gripper on the end plate; ground, tables and obstacles; the object
/// as a free box. The chain is built at joint angles 0 (closed form FK) and the servos bring
/// the arm home during the settle phase. The moving task adds the object's cart on two slides.
#pragma once

#include <string>
#include <vector>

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

/// The moving task's cart servo: its velocity gain per kilogram of cart [1/s] (a time constant
/// of 5 ms for the bare cart; the carried box adds a third to it).
constexpr double kCartServoGain = 200.0;
/// The cart's own friction, below any box's: MuJoCo's contact friction is the larger of the two
/// geoms', so the box's randomized friction is the box-cart contact's.
constexpr double kCartFriction = 0.05;

/// Half spacing of the two rods of a forearm parallelogram, along the arm's tangent [m].
constexpr double kRodHalfSpacing = 0.015;

/// How much wider than the robot's joint range the simulated shoulder hinges' (soft) limits are
/// [rad]: the servos' PD control, not the hinge limit, keeps the arm within the range.
constexpr double kHingeLimitMarginRad = 0.2;

/// Why the platform cannot rest at @p start_W in @p scene before a flight: its collision sphere
/// (platform.collision_radius_m, the planner's) or the arm hanging at home reaches into a table,
/// an obstacle or the object; "" when it can. buildMjcf checks only what every model needs (the
/// simulator compiles its model at one fixed point and moves the platform to each trajectory's
/// start); `talon sim export-mjcf` checks this too, since its start is the file's initial pose.
std::string restingStartProblem(const robot::RobotParams& robot, const scene::Scene& scene,
                                const Vec3& start_W);

/// A named free box of a mission's world (its spec's centre: where it rests at the start).
struct NamedObject {
  std::string name;
  scene::ObjectSpec spec;
};
/// A mission object's body, joint and geom are named this followed by its name.
inline constexpr const char* kMissionObjectPrefix = "object:";

/// The MJCF text. The platform starts at @p start_W (level), the object at its nominal pose;
/// with @p objects (a mission's), those free boxes in place of the scene's object. Throws
/// InputError for a start outside the simulator's sphere or with the arm at home below the
/// ground.
std::string buildMjcf(const robot::RobotParams& robot, const scene::Scene& scene,
                      const SimSettings& settings, const Vec3& start_W,
                      const ArmMasses& masses = {}, const std::vector<NamedObject>& objects = {});

}  // namespace talon::sim
