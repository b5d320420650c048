/// @file
/// The tasks a scene poses, and what is the task's own in a scene: its condition entries (after
/// the platform's start and end) and its geometry. Everything task-specific elsewhere is
/// registered by TaskKind in one place per module (the residual terms in opt/terms.cc, the
/// heuristic in init, the execution events in sim); the prior, Online Evolution, the critic and
/// deployment see a condition vector, a z and the event names given here.
///
/// Tasks:
///  - grasp: pick the object off its table at t_g (the paper's main task);
///  - gate: traverse a narrow gate (a frame of four bars) whose roll and pitch come from the
///    condition, with the platform's thrust axis along the gate's short axis at the crossing
///    time t_g (the paper's Tilted Gate, Discussion);
///  - throw: carry a ball in the gripper and release it at t_g so that it flies into a basket on
///    the ground whose position comes from the condition (the paper's Throw, Discussion);
///  - place: carry the object in the gripper and release it at t_g just above its target pose
///    (on a table, or inside the collection box), the legs of a mission that are not grasps
///    (the paper's real-world validation);
///  - moving: grasp the object at t_g while a cart carries it across a long table at the
///    velocity the condition gives (beyond the paper: issue 25); the grasp point is the object's
///    predicted at t_g and the grasp velocity is the object's plus the scene's relative one.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "talon/core/enum_names.h"
#include "talon/core/schema.h"
#include "talon/core/types.h"

namespace talon::scene {

/// The task of a scene (the scene file's `task:`).
enum class TaskKind {
  kGrasp,   ///< grasp the object at t_g
  kGate,    ///< cross the gate at t_g
  kThrow,   ///< release the ball at t_g into the basket
  kPlace,   ///< release the carried object at t_g onto its target
  kMoving,  ///< grasp the object off its moving cart at t_g
};

/// True for the tasks that pick the object up at t_g (grasp, moving): the same gripper, events
/// and judgement.
inline bool picksUp(TaskKind task) {
  return task == TaskKind::kGrasp || task == TaskKind::kMoving;
}

/// The names of the task's condition entries after [start; end] ("gate.roll_rad", ...).
std::vector<std::string> taskConditionNames(TaskKind task);

/// How many execution events a task names: successive checks of a flown trajectory, each
/// implied by the next, the last one the task's success (the critic's heads, the label columns).
inline constexpr int kTaskEvents = 3;
/// The task's execution events, in order (docs/DECISIONS.md gives their definitions):
///  - grasp: contact (both pads on the object around t_g), lift, complete;
///  - gate: crossed (the platform's centre passed the gate's plane inside the opening), clear
///    (crossed, and no part of the robot touched a bar), complete (clear, and the flight ended
///    with nothing else touched, no crash or divergence);
///  - throw: release (the ball left both pads after the gripper opened and never touched the
///    robot again), entry (released, and the ball was wholly inside the basket), retention
///    (entered, and still inside BasketSpec::retention_after_s after the release, the flight
///    ended with nothing else touched, no crash or divergence);
///  - moving: the grasp's;
///  - place: release (as the throw's, for the object), placed (released, and at the end of the
///    flight, at least PlaceSpec::settle_s after the release, at rest, upright and within
///    PlaceSpec::tolerance_m of its target),
///    complete (placed, and the flight ended with nothing else touched, no crash or divergence).
std::array<const char*, kTaskEvents> taskEventNames(TaskKind task);
/// What happens at the key time t_g: "grasp", "crossing" (gate) or "release" (throw, place).
const char* keyTimeName(TaskKind task);

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The gate of the gate task: a rectangular opening framed by four bars of square section,
/// centred at center_W_m. In the gate's frame G the platform crosses along x_G (the normal),
/// the opening is opening_width_m along y_G and opening_height_m along z_G (its short axis).
/// R_WG = R_y(pitch) R_x(roll), both drawn per condition from the ranges below.
#define TALON_GATE_FIELDS(X)                                                                      \
  X(Vec3, center_W_m, (Vec3(0.0, 0.0, 1.5)), "m", Range::finite(),                                \
    "centre of the opening, world frame (the origin of the local frame)")                         \
  X(double, opening_width_m, 0.5, "m", Range::positive(), "opening along y_G (the long axis)")    \
  X(double, opening_height_m, 0.32, "m", Range::positive(), "opening along z_G (the short axis)") \
  X(double, bar_width_m, 0.04, "m", Range::positive(), "bar section in the gate plane")           \
  X(double, bar_depth_m, 0.04, "m", Range::positive(), "bar section along the normal x_G")        \
  X(double, roll_min_deg, -30.0, "deg", Range::closed(-60.0, 60.0),                               \
    "roll about the normal x_G, lower")                                                           \
  X(double, roll_max_deg, 30.0, "deg", Range::closed(-60.0, 60.0), "roll, upper")                 \
  X(double, pitch_min_deg, -15.0, "deg", Range::closed(-60.0, 60.0),                              \
    "pitch about y (tilts the normal), lower")                                                    \
  X(double, pitch_max_deg, 15.0, "deg", Range::closed(-60.0, 60.0), "pitch, upper")
struct GateSpec {
  TALON_DECLARE_FIELDS(TALON_GATE_FIELDS)
  static const Schema<GateSpec>& schema();
};

/// The basket and the ball of the throw task. The basket is an open box standing on the
/// ground (its floor plate and four walls), at center_W_m moved by the condition's offsets
/// (entries 7 and 8: x and y, within +-offset_max_m). The ball starts held between the pads at
/// the grasp point. The damping ratio of its contacts with the basket sets its bounce: a lone
/// linear spring-damper's restitution is exp(-pi zeta / sqrt(1 - zeta^2)), 0.73 at zeta 0.1 (a
/// tennis ball's on a hard floor); off the basket's floor plate the simulator measures 0.44
/// (the ball sinks through the thin plate onto the ground's damped contact).
#define TALON_BASKET_FIELDS(X)                                                                   \
  X(Vec3, center_W_m, (Vec3(0.0, 0.0, 0.0)), "m", Range::finite(),                               \
    "centre of the basket's bottom at zero offset, world frame (the origin of the local frame)") \
  X(double, inner_m, 0.40, "m", Range::positive(), "inner width and depth (square)")             \
  X(double, wall_height_m, 0.30, "m", Range::positive(), "wall height above the floor plate")    \
  X(double, wall_m, 0.012, "m", Range::positive(), "wall and floor thickness")                   \
  X(double, offset_max_m, 0.3, "m", Range::nonNegative(),                                        \
    "the condition's basket offsets, x and y, lie within +- this")                               \
  X(double, ball_radius_m, 0.033, "m", Range::positive(), "ball radius")                         \
  X(double, ball_mass_kg, 0.058, "kg", Range::positive(), "ball mass")                           \
  X(double, ball_friction, 0.8, "", Range::positive(), "ball Coulomb friction")                  \
  X(double, ball_damping_ratio, 0.1, "", Range::closed(0.01, 1.0),                               \
    "damping ratio of the ball's contacts with the basket (0.1: restitution 0.44 measured)")     \
  X(double, entry_angle_min_deg, 45.0, "deg", Range::closed(0.0, 89.0),                          \
    "the planner: the ball descends at least this steeply through the rim's plane")              \
  X(double, retention_after_s, 2.0, "s", Range::positive(),                                      \
    "retention is judged this long after the release")
struct BasketSpec {
  TALON_DECLARE_FIELDS(TALON_BASKET_FIELDS)
  static const Schema<BasketSpec>& schema();
};

/// The place task's release and its judgement. The scene's object is the carried box, its
/// `center_W_m` its target pose (resting on a table or on the collection box's floor, which a
/// scene lists among its tables); at t_g the end effector is at the grasp point of that pose
/// raised by drop_m.
#define TALON_PLACE_FIELDS(X)                                                     \
  X(double, drop_m, 0.03, "m", Range::nonNegative(),                              \
    "height of the object's bottom above its support at the release")             \
  X(double, tolerance_m, 0.05, "m", Range::positive(),                            \
    "placed: the object's centre at most this far from its target, horizontally") \
  X(double, upright_deg, 20.0, "deg", Range::closed(0.0, 90.0),                   \
    "placed: the object's vertical axis within this of the world's")              \
  X(double, settle_s, 1.5, "s", Range::closed(0.2, 30.0),                         \
    "placed is judged at the end of the flight, at least this long after the release")
struct PlaceSpec {
  TALON_DECLARE_FIELDS(TALON_PLACE_FIELDS)
  static const Schema<PlaceSpec>& schema();
};

/// The moving task's cart and its motion. The object rests on a cart (a plate smaller than its
/// footprint, so the fingers cannot reach it) that slides on the table top, driven by a velocity
/// servo; the condition's entries are the object's horizontal velocity at trajectory time 0
/// (object.vx_m_s, object.vy_m_s: a speed uniform in [0, speed_max_m_s] at a heading uniform
/// within heading_spread_deg of heading_deg, either way when reversible), at which moment the
/// object is at the scene's object pose. A moving condition's end is never above a table: the
/// robot carries the object off it and flies on. A flight may add
/// one unknown change during the approach (MotionChange): at a time uniform in
/// [change_after_min_s, change_after_max_s] the cart's speed is scaled by 1 + u (|u| <= change_
/// speed_fraction) and its heading turned by up to +- change_heading_deg, reached at
/// cart_accel_max_m_s2. The robot observes the object's position at observation_rate_hz with the
/// perception profile's fixed error plus a per-sample noise uniform within +- observation_noise_m.
#define TALON_MOTION_FIELDS(X)                                                                 \
  X(double, speed_max_m_s, 0.5, "m/s", Range::nonNegative(),                                   \
    "the condition's object speed lies in [0, this]")                                          \
  X(double, heading_deg, 90.0, "deg", Range::closed(-180.0, 180.0),                            \
    "the condition's heading lies within heading_spread_deg of this (world, from +x)")         \
  X(double, heading_spread_deg, 15.0, "deg", Range::closed(0.0, 180.0),                        \
    "the heading's spread about heading_deg")                                                  \
  X(bool, reversible, true, "", Range::unchecked(),                                            \
    "the cart runs either way (the heading turned by 180 deg for half the conditions)")        \
  X(double, change_speed_fraction, 0.3, "", Range::closed(0.0, 1.0),                           \
    "a change scales the speed by 1 + u, |u| <= this")                                         \
  X(double, change_heading_deg, 20.0, "deg", Range::closed(0.0, 180.0),                        \
    "and turns the heading by up to +- this")                                                  \
  X(double, change_after_min_s, 0.3, "s", Range::nonNegative(),                                \
    "a change happens this long after the trajectory starts, at the earliest")                 \
  X(double, change_after_max_s, 1.2, "s", Range::nonNegative(), "at the latest")               \
  X(Vec3, cart_size_m, (Vec3(0.04, 0.04, 0.02)), "m", Range::positive(),                       \
    "the cart's full size (inside the object's footprint; the object rests on its top)")       \
  X(double, cart_mass_kg, 1.0, "kg", Range::positive(), "the cart's mass")                     \
  X(double, cart_accel_max_m_s2, 2.0, "m/s^2", Range::positive(),                              \
    "the cart's speed changes at most this fast (friction carries the box up to mu g)")        \
  X(double, observation_rate_hz, 100.0, "Hz", Range::closed(1.0, 1000.0),                      \
    "the robot observes the object's position this often")                                     \
  X(double, observation_noise_m, 0.001, "m", Range::nonNegative(),                             \
    "per-sample position noise, uniform within +- this (on top of the profile's fixed error)") \
  X(double, estimate_window_s, 0.2, "s", Range::positive(),                                    \
    "the object's velocity is the least-squares slope of the observations of this window")
struct MotionSpec {
  TALON_DECLARE_FIELDS(TALON_MOTION_FIELDS)
  static const Schema<MotionSpec>& schema();
};

/// A box of half sizes @p half_m in its frame (centre @p center_W_m, axes the columns of
/// @p R_W): the gate's bars.
struct OrientedBox {
  Vec3 center_W_m = Vec3::Zero();
  Mat3 R_W = Mat3::Identity();
  Vec3 half_m = Vec3::Constant(0.1);
  /// Signed distance of @p p_W [m]; @p gradient (may be null) receives d/dp (unit where the
  /// distance is not at an edge or corner).
  double signedDistance(const Vec3& p_W, Vec3* gradient = nullptr) const;
};

/// The gate for one condition: its attitude and its four bars.
struct GatePose {
  Vec3 center_W_m = Vec3::Zero();  ///< centre of the opening
  Mat3 R_WG = Mat3::Identity();    ///< gate frame to world
  std::array<OrientedBox, 4> bars;
  /// Normal (crossing direction), long axis and short axis, world frame.
  Vec3 normal() const { return R_WG.col(0); }
  Vec3 longAxis() const { return R_WG.col(1); }
  Vec3 shortAxis() const { return R_WG.col(2); }
  /// Where the platform crosses: the centre moved along the short axis so that a body-frame
  /// height @p profile_mid_z (robot::foldedProfileMidZ, the middle of the folded whole-body
  /// profile) is at the centre of the opening [m].
  Vec3 crossingPoint(double profile_mid_z) const {
    return center_W_m - profile_mid_z * shortAxis();
  }
};

/// The basket for one condition: its walls and floor, and where the planner aims the ball.
struct BasketPose {
  Vec3 center_W_m = Vec3::Zero();    ///< centre of the basket's bottom (the ground under it)
  std::array<OrientedBox, 5> walls;  ///< the floor plate, then the walls at +x, -x, +y, -y
  double floor_z_m = 0.0;            ///< top of the floor plate [m]
  double rim_z_m = 0.0;              ///< top of the walls [m]
  double inner_half_m = 0.0;         ///< half the inner width [m]
  /// The ball's centre where its aim is judged: above the basket's centre with the ball's bottom
  /// at the rim.
  Vec3 aim(double ball_radius_m) const {
    return Vec3(center_W_m.x(), center_W_m.y(), rim_z_m + ball_radius_m);
  }
  /// A ball of radius @p r centred at @p p_W lies wholly inside (below the rim, within the
  /// walls, above the floor by @p slack_m at most below its resting height).
  bool holds(const Vec3& p_W, double r, double slack_m = 1e-3) const {
    const Vec3 q = p_W - center_W_m;
    return std::abs(q.x()) <= inner_half_m - r + slack_m &&
           std::abs(q.y()) <= inner_half_m - r + slack_m && p_W.z() <= rim_z_m - r + slack_m &&
           p_W.z() >= floor_z_m + r - slack_m;
  }
};
/// The basket of @p spec moved by (@p dx_m, @p dy_m): the one geometry of planner and simulator.
BasketPose basketPose(const BasketSpec& spec, double dx_m, double dy_m);

/// R_y(pitch) R_x(roll).
Mat3 gateRotation(double roll_rad, double pitch_rad);
/// The gate of @p spec at roll @p roll_rad and pitch @p pitch_rad: the one geometry the planner
/// and the simulator share.
GatePose gatePose(const GateSpec& spec, double roll_rad, double pitch_rad);

}  // namespace talon::scene

template <>
struct talon::EnumNames<talon::scene::TaskKind> {
  static constexpr const char* names[] = {"grasp", "gate", "throw", "place", "moving"};
};
