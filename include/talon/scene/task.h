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
///    time t_g (the paper's Tilted Gate, Discussion).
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
  kGrasp,  ///< grasp the object at t_g
  kGate,   ///< cross the gate at t_g
};

/// The names of the task's condition entries after [start; end] ("gate.roll_rad", ...).
std::vector<std::string> taskConditionNames(TaskKind task);

/// How many execution events a task names: successive checks of a flown trajectory, each
/// implied by the next, the last one the task's success (the critic's heads, the label columns).
inline constexpr int kTaskEvents = 3;
/// The task's execution events, in order (docs/DECISIONS.md gives their definitions):
///  - grasp: contact (both pads on the object around t_g), lift, complete;
///  - gate: crossed (the platform's centre passed the gate's plane inside the opening), clear
///    (crossed, and no part of the robot touched a bar), complete (clear, and the flight ended
///    with nothing else touched, no crash or divergence).
std::array<const char*, kTaskEvents> taskEventNames(TaskKind task);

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

/// R_y(pitch) R_x(roll).
Mat3 gateRotation(double roll_rad, double pitch_rad);
/// The gate of @p spec at roll @p roll_rad and pitch @p pitch_rad: the one geometry the planner
/// and the simulator share.
GatePose gatePose(const GateSpec& spec, double roll_rad, double pitch_rad);

}  // namespace talon::scene

template <>
struct talon::EnumNames<talon::scene::TaskKind> {
  static constexpr const char* names[] = {"grasp", "gate"};
};
