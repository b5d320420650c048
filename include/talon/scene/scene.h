/// @file
/// A grasp scene: ground, tables, the object to grasp, obstacles and the desired grasp, loaded
/// from YAML (see config/scenes/grasp.yaml). The local frame of the trajectory prior is the
/// world frame translated to the desired grasp point (x along the approach; yaw is held 0, so
/// the approach is the world +x axis).
#pragma once

#include <string>
#include <vector>

#include "talon/core/rng.h"
#include "talon/core/schema.h"
#include "talon/core/types.h"
#include "talon/scene/primitives.h"

namespace talon::scene {

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The object to grasp: a free box resting on a table.
#define TALON_OBJECT_FIELDS(X)                                                                \
  X(Vec3, center_W_m, (Vec3(0.0, 0.0, 0.79)), "m", Range::finite(), "centre in the world frame") \
  X(Vec3, size_m, (Vec3(0.06, 0.06, 0.08)), "m", Range::positive(), "full size")              \
  X(double, mass_kg, 0.36, "kg", Range::positive(), "nominal mass (randomized by the simulator)") \
  X(double, friction, 0.8, "", Range::positive(), "nominal Coulomb friction")
struct ObjectSpec {
  TALON_DECLARE_FIELDS(TALON_OBJECT_FIELDS)
  static const Schema<ObjectSpec>& schema();
};

/// The desired grasp. The grasp point is the object's top-face centre minus depth_m (the
/// midpoint between the finger pads).
#define TALON_GRASP_FIELDS(X)                                                                 \
  X(double, depth_m, 0.025, "m", Range::nonNegative(),                                        \
    "depth of the grasp point below the top face, < object height")                           \
  X(Vec3, v_des_W_m_s, (Vec3(0.0, 0.0, -0.1)), "m/s", Range::finite(),                        \
    "desired end-effector velocity at t_g")                                                   \
  X(Vec3, o_des_W, (Vec3(0.0, 0.0, 1.0)), "", Range::finite(), "desired thrust direction at t_g (unit)")
struct GraspSpec {
  TALON_DECLARE_FIELDS(TALON_GRASP_FIELDS)
  static const Schema<GraspSpec>& schema();
};

/// Ranges of the task condition c = [start; end] platform positions in the local frame.
#define TALON_CONDITION_FIELDS(X)                                                             \
  X(Vec3, start_min_m, (Vec3(-2.0, -0.6, 0.2)), "m", Range::finite(), "lower corner of the start box") \
  X(Vec3, start_max_m, (Vec3(-1.0, 0.6, 0.8)), "m", Range::finite(), "upper corner of the start box") \
  X(Vec3, end_min_m, (Vec3(1.0, -0.6, 0.2)), "m", Range::finite(), "lower corner of the end box") \
  X(Vec3, end_max_m, (Vec3(2.0, 0.6, 0.8)), "m", Range::finite(), "upper corner of the end box")
struct ConditionRanges {
  TALON_DECLARE_FIELDS(TALON_CONDITION_FIELDS)
  static const Schema<ConditionRanges>& schema();
};

/// Everything the planner knows about the world.
struct Scene {
  std::string name = "grasp";         ///< scene name
  double ground_z_m = 0.0;            ///< ground height [m]
  std::vector<Primitive> tables;      ///< supporting surfaces (boxes)
  ObjectSpec object;                  ///< the object to grasp
  std::vector<Primitive> obstacles;   ///< other obstacles
  GraspSpec grasp;                    ///< the desired grasp
  ConditionRanges conditions;         ///< condition sampler ranges
  std::string source = "<defaults>";  ///< file it was loaded from

  /// The default grasp scene: a 0.6 x 0.6 x 0.75 m table at the origin and the 6 x 6 x 8 cm box.
  static Scene defaultScene();

  /// The desired grasp point p_e^des in the world frame [m].
  Vec3 graspPoint() const;
  /// The object as a primitive.
  Primitive objectPrimitive() const {
    return Primitive::box(object.center_W_m, object.size_m, "object");
  }
  /// Local (grasp-centred) to world coordinates.
  Vec3 localToWorld(const Vec3& p_local) const { return p_local + graspPoint(); }
  /// World to local coordinates.
  Vec3 worldToLocal(const Vec3& p_W) const { return p_W - graspPoint(); }
  /// Smallest signed distance of @p p_W to the tables and obstacles (not the object, not the
  /// ground); +inf if there are none. @p gradient (may be null) receives its gradient.
  double clearance(const Vec3& p_W, Vec3* gradient = nullptr) const;

  /// Throws ConfigError naming the file and the field.
  void validate() const;
};

/// Loads a scene file and validates it. Throws ConfigError naming the file and the field.
Scene loadScene(const std::string& path);

/// Path of the default scene shipped in the repository.
std::string defaultScenePath();

/// A task condition: start and end platform positions in the local frame [m].
struct Condition {
  Vec3 start_local_m = Vec3::Zero();  ///< start platform position (local) [m]
  Vec3 end_local_m = Vec3::Zero();    ///< end platform position (local) [m]
  /// As the 6-vector c = [start; end].
  Vec6 vector() const;
  /// From the 6-vector c.
  static Condition fromVector(const Vec6& c);
};

/// Draws conditions uniformly from the scene's ranges: condition k of seed s is
/// Rng::forStream(s, k), so any subset can be regenerated independently.
Condition sampleCondition(const ConditionRanges& ranges, std::uint64_t seed, std::uint64_t index);

}  // namespace talon::scene
