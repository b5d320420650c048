/// @file
/// Heuristic initialization (`eq:heuristic_initialization`): A* on a voxel
/// grid for the platform from the start through the platform's grasp position to the end,
/// line-of-sight shortcutting, a safe flight corridor of axis-aligned boxes around the path
/// segments, waypoints placed along the path (the grasp waypoint with the arm extended over the
/// object) and durations from a trapezoidal speed profile. It is deliberately coarse: it is the
/// baseline the learned priors are compared against.
#pragma once

#include <string>
#include <vector>

#include "talon/core/schema.h"
#include "talon/core/types.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/traj/z_layout.h"

namespace talon::init {

/// Settings of the heuristic (config/heuristic.yaml).
#define TALON_HEURISTIC_FIELDS(X)                                                                \
  X(double, grid_resolution_m, 0.1, "m", Range::positive(), "voxel size of the path search")     \
  X(double, bounds_margin_m, 0.6, "m", Range::nonNegative(),                                     \
    "search box = bounding box of the key points + this")                                        \
  X(double, speed_m_s, 1.5, "m/s", Range::positive(), "cruise speed of the trapezoidal profile") \
  X(double, acceleration_m_s2, 2.0, "m/s^2", Range::positive(),                                  \
    "acceleration of the trapezoidal profile")                                                   \
  X(int, max_expansions, 200000, "", Range::atLeast(1), "A* expansion budget per search")        \
  X(double, gate_approach_m, 0.6, "m", Range::positive(),                                        \
    "gate task: the path runs straight along the gate's normal from this far before the "        \
    "crossing point to this far after it")                                                       \
  X(double, throw_height_m, 0.9, "m", Range::positive(),                                         \
    "throw task: the ball is released this high above the basket's aim")                         \
  X(double, throw_distance_m, 0.45, "m", Range::nonNegative(),                                   \
    "throw task: ... this far before it horizontally, flying from the start towards it")         \
  X(double, throw_approach_m, 0.5, "m", Range::positive(),                                       \
    "throw task: the path runs straight through the release point from this far before to "      \
    "this far after it")
struct HeuristicSettings {
  TALON_DECLARE_FIELDS(TALON_HEURISTIC_FIELDS)
  static const Schema<HeuristicSettings>& schema();

  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};
/// Loads and validates a heuristic settings file.
HeuristicSettings loadHeuristicSettings(const std::string& path);
/// Path of config/heuristic.yaml.
std::string defaultHeuristicPath();

/// An axis-aligned box of the safe flight corridor.
struct CorridorBox {
  Vec3 lower_m = Vec3::Zero();  ///< lower corner [m]
  Vec3 upper_m = Vec3::Zero();  ///< upper corner [m]
};

/// The heuristic's output.
struct HeuristicResult {
  bool ok = false;                    ///< false if no initialization could be built
  std::string message;                ///< why not, when !ok
  VecX z;                             ///< z in the layout of the settings (traj::ZLayout)
  std::vector<Vec3> path_W;           ///< shortcut platform path, start -> grasp -> end [m]
  std::vector<CorridorBox> corridor;  ///< one box per path segment
  double init_ms = 0.0;               ///< wall time [ms]
};

/// The heuristic initializer for one robot and scene. Immutable; thread-safe.
class HeuristicInitializer {
 public:
  HeuristicInitializer(const robot::RobotParams& robot, const scene::Scene& scene,
                       const HeuristicSettings& settings, const traj::ZLayout& layout);

  /// Initialization for platform endpoints in the world frame [m] (a task without condition
  /// entries: the grasp).
  HeuristicResult initialize(const Vec3& start_W, const Vec3& end_W) const;
  /// The same for a task whose condition has @p task_entries after the start and end (the
  /// gate's roll and pitch). The grasp: the path passes the platform's grasp position with the
  /// arm extended; the gate: it runs straight through the crossing point along the gate's
  /// normal (gate_approach_m before and after it), the arm at home; the moving object: the
  /// grasp's passage where the object will be at the allocated grasp time.
  HeuristicResult initialize(const Vec3& start_W, const Vec3& end_W,
                             const VecX& task_entries) const;

  /// The platform position at the grasp with a level attitude and the arm at the grasp
  /// extension: p_des - ^B p_D - (0, 0, grasp_extension) [m].
  Vec3 graspPlatformPosition() const;

  /// True if a platform at @p p_W would collide (inflated by radius and margin) or be below
  /// the ground.
  bool platformBlocked(const Vec3& p_W) const;

 private:
  /// Substitutions of the grasp time into a moving object's grasp point.
  static constexpr int kMovingSubstitutions = 3;
  /// initialize() with the grasp passage moved by @p grasp_shift [m].
  HeuristicResult build(const Vec3& start_W, const Vec3& end_W, const VecX& task_entries,
                        const Vec3& grasp_shift) const;
  bool search(const Vec3& from, const Vec3& to, const Vec3& lower, std::vector<Vec3>* path,
              std::string* message) const;
  bool segmentFree(const Vec3& a, const Vec3& b) const;
  CorridorBox growBox(const Vec3& a, const Vec3& b) const;

  robot::RobotParams robot_;
  scene::Scene scene_;
  HeuristicSettings settings_;
  traj::ZLayout layout_;
  double inflation_m_;
};

}  // namespace talon::init
