/// @file
/// A grasp scene: ground, tables, the object to grasp, obstacles and the desired grasp, loaded
/// from YAML (see config/scenes/grasp.yaml). The local frame of the trajectory prior is the
/// world frame translated to the desired grasp point (x along the approach; yaw is held 0, so
/// the approach is the world +x axis).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "talon/core/rng.h"
#include "talon/core/schema.h"
#include "talon/core/types.h"
#include "talon/scene/primitives.h"
#include "talon/scene/task.h"

namespace talon {
class YamlReader;
}

namespace talon::scene {

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The object to grasp: a free box resting on a table.
#define TALON_OBJECT_FIELDS(X)                                                                    \
  X(Vec3, center_W_m, (Vec3(0.0, 0.0, 0.79)), "m", Range::finite(), "centre in the world frame")  \
  X(Vec3, size_m, (Vec3(0.06, 0.06, 0.08)), "m", Range::positive(), "full size")                  \
  X(double, mass_kg, 0.36, "kg", Range::positive(), "nominal mass (randomized by the simulator)") \
  X(double, friction, 0.8, "", Range::positive(), "nominal Coulomb friction")
struct ObjectSpec {
  TALON_DECLARE_FIELDS(TALON_OBJECT_FIELDS)
  static const Schema<ObjectSpec>& schema();
};

/// The desired grasp. The grasp point is the object's top-face centre minus depth_m (the
/// midpoint between the finger pads).
#define TALON_GRASP_FIELDS(X)                                          \
  X(double, depth_m, 0.025, "m", Range::nonNegative(),                 \
    "depth of the grasp point below the top face, < object height")    \
  X(Vec3, v_des_W_m_s, (Vec3(0.0, 0.0, -0.1)), "m/s", Range::finite(), \
    "desired end-effector velocity at t_g")                            \
  X(Vec3, o_des_W, (Vec3(0.0, 0.0, 1.0)), "", Range::finite(),         \
    "desired thrust direction at t_g (unit)")                          \
  X(Vec3, held_offset_m, (Vec3::Zero()), "m", Range::finite(),         \
    "the held object's centre from the grasp point, horizontal (z 0)")
struct GraspSpec {
  TALON_DECLARE_FIELDS(TALON_GRASP_FIELDS)
  static const Schema<GraspSpec>& schema();
};

/// The families of task conditions (ConditionRanges::family).
enum class ConditionFamily {
  kLocal,    ///< the local range a grasp mission meets (distance, azimuth, height)
  kThrough,  ///< the earlier straight swoop (start and end boxes)
};

/// The distribution of task conditions c = [start; end] (platform positions in the local frame,
/// x along the approach). Family "local" (the default, the local range a mission meets): the
/// start at a horizontal distance uniform in [start_distance_min_m, start_distance_max_m]
/// behind the grasp point, at an azimuth uniform within +-start_azimuth_deg of the approach
/// direction (-x of the grasp point); the end at a distance uniform in
/// [end_distance_min_m, end_distance_max_m] at an azimuth uniform within +-end_azimuth_deg of
/// straight ahead (180 = any direction, turning back included); both heights uniform in
/// [height_min_m, height_max_m] relative to the grasp point. Family "through" (the earlier
/// straight swoop): start and end uniform in the boxes [start_min_m, start_max_m] and
/// [end_min_m, end_max_m]. Draws whose start or end collides with the scene are rejected (see
/// ConditionSampler).
#define TALON_CONDITION_FIELDS(X)                                                                  \
  X(ConditionFamily, family, ConditionFamily::kLocal, "", Range::unchecked(), "local or through")  \
  X(double, start_distance_min_m, 0.8, "m", Range::nonNegative(), "local: start distance, lower")  \
  X(double, start_distance_max_m, 2.5, "m", Range::positive(), "local: start distance, upper")     \
  X(double, start_azimuth_deg, 60.0, "deg", Range::closed(0.0, 180.0),                             \
    "local: start within +- this of the approach direction")                                       \
  X(double, end_distance_min_m, 0.8, "m", Range::nonNegative(), "local: end distance, lower")      \
  X(double, end_distance_max_m, 2.5, "m", Range::positive(), "local: end distance, upper")         \
  X(double, end_azimuth_deg, 180.0, "deg", Range::closed(0.0, 180.0),                              \
    "local: end within +- this of straight ahead (180: any direction)")                            \
  X(double, height_min_m, -0.4, "m", Range::finite(),                                              \
    "local: height above the grasp point, lower")                                                  \
  X(double, height_max_m, 1.0, "m", Range::finite(), "local: height above the grasp point, upper") \
  X(Vec3, start_min_m, (Vec3(-2.0, -0.6, 0.2)), "m", Range::finite(),                              \
    "through: start box, lower corner")                                                            \
  X(Vec3, start_max_m, (Vec3(-1.0, 0.6, 0.8)), "m", Range::finite(),                               \
    "through: start box, upper corner")                                                            \
  X(Vec3, end_min_m, (Vec3(1.0, -0.6, 0.2)), "m", Range::finite(),                                 \
    "through: end box, lower corner")                                                              \
  X(Vec3, end_max_m, (Vec3(2.0, 0.6, 0.8)), "m", Range::finite(), "through: end box, upper corner")
struct ConditionRanges {
  TALON_DECLARE_FIELDS(TALON_CONDITION_FIELDS)
  static const Schema<ConditionRanges>& schema();
  /// True for the "through" family.
  bool through() const { return family == ConditionFamily::kThrough; }
};

/// How far the object's bottom face may be from the surface it rests on, and how far it may
/// reach into a table, in a valid scene [m].
inline constexpr double kRestToleranceM = 1e-3;

struct Condition;

/// Everything the planner knows about the world.
struct Scene {
  std::string name = "grasp";         ///< scene name
  TaskKind task = TaskKind::kGrasp;   ///< the task the scene poses
  double ground_z_m = 0.0;            ///< ground height [m]
  std::vector<Primitive> tables;      ///< supporting surfaces (boxes)
  ObjectSpec object;                  ///< the object to grasp
  std::vector<Primitive> obstacles;   ///< other obstacles
  GraspSpec grasp;                    ///< the desired grasp
  ConditionRanges conditions;         ///< condition sampler ranges
  GateSpec gate;                      ///< the gate (task gate only)
  BasketSpec basket;                  ///< the basket and the ball (task throw only)
  PlaceSpec place;                    ///< the release and its judgement (task place only)
  MotionSpec motion;                  ///< the cart and its motion (task moving only)
  std::string source = "<defaults>";  ///< file it was loaded from

  /// The default grasp scene: a 0.6 x 0.6 x 0.75 m table at the origin and the 6 x 6 x 8 cm box.
  static Scene defaultScene();

  /// The desired end-effector point at t_g in the world frame [m]: the grasp point p_e^des
  /// (grasp), the release point (place: the grasp point of the object's target pose raised by
  /// place.drop_m). The object's centre lies grasp.held_offset_m from it horizontally (a
  /// mission's place: where the grasp left the box between the pads).
  Vec3 graspPoint() const;
  /// The task's key point, the origin of the local frame [m]: the grasp point (grasp), the
  /// gate's centre (gate), the basket's bottom centre at zero offset (throw), the release point
  /// (place).
  Vec3 keyPoint() const;
  /// True when the scene has a free object (the grasp's on its table, the place's carried).
  bool hasObject() const { return picksUp(task) || task == TaskKind::kPlace; }
  /// The object's velocity of condition @p c (task moving: its entries, horizontal; zero for
  /// the others) [m/s].
  Vec3 objectVelocity(const Condition& c) const;
  /// Where the desired grasp point is at trajectory time @p t_s for condition @p c: graspPoint()
  /// moved by the condition's object shift and, for the moving task, by the object's velocity
  /// times @p t_s (the constant-velocity prediction the planner plans to) [m].
  Vec3 graspPointAt(const Condition& c, double t_s) const;
  /// The height the object's bottom rests at when it stands on a table top: that top, raised by
  /// the cart for the moving task [m].
  double supportAbove(double table_top_z) const;
  /// True when the gripper holds the object before t_g (place) rather than after (grasp).
  bool carriedBeforeKeyTime() const { return task == TaskKind::kPlace; }
  /// Number of entries of a condition vector, 6 + the task's entries.
  int conditionSize() const { return 6 + static_cast<int>(taskConditionNames(task).size()); }
  /// Why @p c is not a condition of this scene's task ("" when it is): its task entries (count,
  /// finite, inside the scene's ranges) and a start or end closer than @p clearance_m to the
  /// task's boxes (taskBoxes).
  std::string taskConditionProblem(const Condition& c, double clearance_m) const;
  /// The gate at condition @p c (task gate; c's roll and pitch).
  GatePose gatePose(const Condition& c) const;
  /// The basket at condition @p c (task throw; c's offsets).
  BasketPose basketPose(const Condition& c) const;
  /// The solid boxes the condition places (the gate's bars, the basket's floor and walls; none
  /// for the grasp), which the robot must clear.
  std::vector<OrientedBox> taskBoxes(const Condition& c) const;
  /// A sphere (centre, radius) holding taskBoxes of every condition [m].
  std::pair<Vec3, double> taskBoxesBound() const;
  /// The object as a primitive.
  Primitive objectPrimitive() const {
    return Primitive::box(object.center_W_m, object.size_m, "object");
  }
  /// Local (grasp-centred) to world coordinates.
  Vec3 localToWorld(const Vec3& p_local) const { return p_local + keyPoint(); }
  /// World to local coordinates.
  Vec3 worldToLocal(const Vec3& p_W) const { return p_W - keyPoint(); }
  /// Smallest signed distance of @p p_W to the tables and obstacles (not the object, not the
  /// ground); +inf if there are none. @p gradient (may be null) receives its gradient.
  double clearance(const Vec3& p_W, Vec3* gradient = nullptr) const;

  /// Throws ConfigError naming the file and the field (also when the object does not rest on
  /// the ground or a table top, or reaches into a table).
  void validate() const;
};

/// The held object's bottom face from the grasp point [m]: its centre and four corners (upright,
/// at grasp.held_offset_m, yaw 0), what the planner keeps clear of the tables while carrying.
std::vector<Vec3> carriedBottom(const Scene& scene);

/// @p scene moved by @p shift_m: its ground, tables, obstacles, object, gate and basket (the
/// local frame moves with its key point; a condition means the same in both). A mission's leg
/// is planned in its task's frame: its scene moved so that its key point is the task scene's,
/// where the prior learned its initializations (they are world coordinates of that scene).
Scene translated(const Scene& scene, const Vec3& shift_m);

/// Loads a scene file and validates it. Throws ConfigError naming the file and the field.
Scene loadScene(const std::string& path);
/// The primitives of the optional list at @p key of @p reader (a scene's or a mission's
/// `tables` and `obstacles`: type box, cylinder or sphere with their sizes).
std::vector<Primitive> readPrimitives(YamlReader& reader, const std::string& key);
/// The `tables` of @p reader (a scene's or a mission's): primitives that must be boxes (the
/// object rests on a table's top); ConfigError naming @p source and the table otherwise.
std::vector<Primitive> readTables(YamlReader& reader, const std::string& source);

/// Path of the default scene shipped in the repository.
std::string defaultScenePath();

/// A task condition: start and end platform positions in the local frame [m], followed by the
/// task's own entries (scene::taskConditionNames; none for the grasp, the gate's roll and pitch).
struct Condition {
  /// Where a plan starts when it is not at rest: a replan from a reference in flight (issue 25).
  /// The end effector's position in F_D and the velocity and acceleration of [p_b; ^D p_e].
  struct Motion {
    Vec3 p_D = Vec3::Zero();  ///< end effector in F_D [m]
    Vec6 v = Vec6::Zero();    ///< [m/s]
    Vec6 a = Vec6::Zero();    ///< [m/s^2]
  };
  Vec3 start_local_m = Vec3::Zero();  ///< start platform position (local) [m]
  Vec3 end_local_m = Vec3::Zero();    ///< end platform position (local) [m]
  VecX task = VecX();                 ///< the task's entries (empty for the grasp)
  /// Not part of the vector c (the prior's input); a replan's own:
  /// the start's motion (none: at rest with the end effector at home, every other plan);
  std::optional<Motion> start_motion;
  /// and where the object is at trajectory time 0 relative to the scene's object pose [m] (a
  /// replan of a moving object: the local frame stays the scene's).
  Vec3 object_shift_m = Vec3::Zero();
  /// As the vector c = [start; end; task] (the prior's input).
  VecX vector() const;
  /// Number of entries of vector().
  int size() const { return 6 + static_cast<int>(task.size()); }
  /// From the vector c (at least 6 entries; the rest are the task's).
  static Condition fromVector(const VecX& c);
  /// The condition of @p start and @p end (local) and the task's entries @p task, at rest.
  static Condition of(const Vec3& start, const Vec3& end, VecX task = VecX());
};

/// Draws one condition of @p ranges from @p rng (no collision check); the task's entries of
/// @p scene come after the start and end, drawn from the same stream.
Condition drawCondition(const ConditionRanges& ranges, Rng& rng);
Condition drawCondition(const Scene& scene, Rng& rng);
/// Why @p c lies outside the range @p ranges draws from ("" when inside; its start and end
/// only): the local family's distances, azimuths and heights, the through family's boxes.
std::string conditionRangeProblem(const ConditionRanges& ranges, const Condition& c);

/// The scene's condition sampler: condition k of seed s is drawn from Rng::forStream(s, k),
/// redrawn from the same stream while the start or the end collides (so any subset can be
/// regenerated independently, and the result depends only on the scene file, the clearance
/// and (s, k)). A platform position collides when a sphere of radius clearance_m around it, or
/// around the end effector hanging at home below it (ee_offset_m from the platform), meets a
/// table, an obstacle, the object or the ground.
class ConditionSampler {
 public:
  /// @p clearance_m: platform collision radius + margin [m]; @p ee_offset_m: home end-effector
  /// position relative to the platform, world frame (level platform) [m]; @p ee_clearance_m:
  /// clearance kept around it [m].
  ConditionSampler(const Scene& scene, double clearance_m, const Vec3& ee_offset_m,
                   double ee_clearance_m);
  /// Condition @p index of @p seed; @p rejected (may be null) receives the redraws it needed.
  /// Throws InputError if 1000 draws in a row collide (a range inside the scene's obstacles).
  Condition sample(std::uint64_t seed, std::uint64_t index, int* rejected = nullptr) const;
  /// True if a platform at the local position @p p_local collides (see the class comment).
  bool collides(const Vec3& p_local) const;

 private:
  const Scene* scene_;
  double clearance_m_;
  Vec3 ee_offset_m_;
  double ee_clearance_m_;
};

}  // namespace talon::scene

template <>
struct talon::EnumNames<talon::scene::ConditionFamily> {
  static constexpr const char* names[] = {"local", "through"};
};
