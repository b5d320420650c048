/// @file
/// A mission (issue 24; the paper's real-world validation): a world of tables (the collection
/// box's floor and walls among them) and obstacles (trees), objects resting on tables, the
/// robot's start, and the ordered legs: grasp an object, place the carried object on a table's
/// top. Loaded from YAML (config/missions/*.yaml). Every leg is planned in its own local frame
/// from its leg scene (legScene): the world, the leg's object as the scene's object (where it
/// rests, for a grasp; its target pose, for a place) and every other object as an obstacle
/// where the earlier legs left it. The leg ends where the next one starts: its staging point,
/// behind the next leg's key point along the approach (+x; yaw is held 0).
#pragma once

#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/scene/scene.h"

namespace talon::mission {

/// An object of the mission: a box that rests on a table at the start.
struct MissionObject {
  std::string name;        ///< unique
  std::string table;       ///< the table it rests on at the start
  Vec2 offset_m;           ///< its centre from the table top's centre, horizontally [m]
  scene::ObjectSpec spec;  ///< size, mass, friction; center_W_m: where it rests at the start
};

/// What a leg does.
enum class LegKind {
  kGrasp,  ///< grasp the object where it rests (the grasp task)
  kPlace,  ///< release the carried object onto a table's top (the place task)
};

/// One leg.
struct Leg {
  LegKind kind = LegKind::kGrasp;
  std::string object;            ///< the object grasped, or placed (the one carried)
  std::string table;             ///< place: the table on whose top the target is ("" for a grasp)
  Vec2 offset_m = Vec2::Zero();  ///< place: the target's centre from the top's centre [m]
};

/// A mission file.
struct Mission {
  std::string name;
  std::string source = "<defaults>";  ///< the file it was loaded from
  double ground_z_m = 0.0;
  std::vector<scene::Primitive> tables;     ///< boxes (source tables, the collection box)
  std::vector<scene::Primitive> obstacles;  ///< trees and other solids
  std::vector<MissionObject> objects;
  std::vector<Leg> legs;
  Vec3 start_W_m = Vec3::Zero();  ///< the platform's start (hovering) [m]
  /// Where a leg ends: this far behind the next leg's key point along -x, this high above it
  /// (inside the local range the priors learned: 0.8-2.5 m, -0.4-1.0 m above) [m].
  double staging_distance_m = 1.2, staging_height_m = 0.5;
  /// The last leg ends this far ahead (+x) and high above its key point [m].
  double final_distance_m = 1.2, final_height_m = 0.5;
};

/// Loads and checks a mission file: every name known and unique, the legs in order (a grasp of
/// an object at rest while nothing is carried, then its place), every leg's scene valid (the
/// objects rest on their tables, a place's target is on a table's top and clear of the
/// obstacles and the other objects), the start clear of the world. Throws ConfigError naming
/// the file, and the leg when it is a leg's.
Mission loadMission(const std::string& path);

/// @p base with the mission's world: its ground, tables (the collection box among them) and
/// obstacles, named after the mission and its file (its object and specs are @p base's).
scene::Scene withWorld(const Mission& mission, scene::Scene base = {});

/// Where every object rests before leg @p leg (the earlier legs' places moved theirs).
std::vector<Vec3> restingCentres(const Mission& mission, int leg);

/// The target pose (centre) of the place leg @p leg: resting upright on its table's top at the
/// leg's offset from the top's centre [m].
Vec3 placeTarget(const Mission& mission, int leg);

/// The scene leg @p leg is planned and flown in. @p grasp and @p place are the grasp's and the
/// place's scene files (their grasp, place and condition specs are the legs'); the world, the
/// leg's object and the other objects (as box obstacles) are the mission's.
scene::Scene legScene(const Mission& mission, int leg, const scene::Scene& grasp,
                      const scene::Scene& place);

/// The same with the objects resting at @p centres (one per object; the carried one's is not
/// used): where the flight saw them before the leg.
scene::Scene legScene(const Mission& mission, int leg, const scene::Scene& grasp,
                      const scene::Scene& place, const std::vector<Vec3>& centres);

/// A staging point keeps this far inside the next leg's start azimuth [deg] and inside both
/// legs' distance ranges [m]; turning it by one radian from the direction toward the previous
/// leg costs as much as moving it this far from staging_distance_m [m].
inline constexpr double kAzimuthMarginDeg = 10.0;
inline constexpr double kStagingMarginM = 0.15;
inline constexpr double kStagingTurnCostM = 0.5;

/// The platform position where leg @p leg ends (world): the next leg's staging point, or the
/// final point after the last leg (final_distance_m ahead, final_height_m above its key point).
/// The staging point lies staging_height_m above the next leg's key point, behind it (within
/// its start azimuth less kAzimuthMarginDeg), at a distance inside the next leg's start range
/// and, from this leg's key point, inside this leg's end range (both less kStagingMarginM):
/// of those points the nearest to staging_distance_m turned toward this leg's key point. When
/// none is, the point at staging_distance_m (loadMission then refuses the leg as unreachable).
/// @p scenes: every leg's scene (legScene).
Vec3 legEnd(const Mission& mission, const std::vector<scene::Scene>& scenes, int leg);
/// Where leg @p leg starts: the mission's start, or the previous leg's end.
Vec3 legStart(const Mission& mission, const std::vector<scene::Scene>& scenes, int leg);

/// The default mission files (config/missions/NAME.yaml).
std::string missionPath(const std::string& name);

}  // namespace talon::mission

template <>
struct talon::EnumNames<talon::mission::LegKind> {
  static constexpr const char* names[] = {"grasp", "place"};
};
