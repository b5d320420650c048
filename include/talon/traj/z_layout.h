/// @file
/// The typed layout of the decision vector z = [w_1 .. w_{M-1}, T_1 .. T_M]
/// (`eq:trajectory_parameter`): M - 1 whole-body waypoints of six entries each, waypoint-major,
/// w_i = [p_b (3, platform, world or local frame) [m]; ^D p_e (3, end effector in F_D) [m]],
/// followed by the M piece durations [s]. The number of pieces and the grasp waypoint come from
/// the optimizer settings (OptimizerSettings::layout()); nothing else spells the offsets.
#pragma once

#include "talon/core/error.h"
#include "talon/core/types.h"

namespace talon::traj {

/// The grasp time t_g = T_1 + ... + T_g [s] of the piece @p durations (any Eigen vector
/// expression) with 1-based grasp waypoint @p grasp_waypoint: the one definition of t_g.
template <class V>
double graspTime(const V& durations, int grasp_waypoint) {
  return durations.head(grasp_waypoint).sum();
}

/// Offsets into z for M pieces and the 1-based grasp waypoint g (t_g = T_1 + ... + T_g).
class ZLayout {
 public:
  /// Entries per waypoint: platform position (3) and end-effector position in F_D (3).
  static constexpr int kWaypointDim = 6;

  ZLayout(int pieces = 6, int grasp_waypoint = 3) : pieces_(pieces), grasp_(grasp_waypoint) {
    TALON_DEMAND(pieces >= 1 && grasp_waypoint >= 1 && grasp_waypoint <= pieces,
                 "ZLayout: needs pieces >= 1 and 1 <= grasp waypoint <= pieces");
  }

  /// M.
  int pieces() const { return pieces_; }
  /// M - 1.
  int waypoints() const { return pieces_ - 1; }
  /// 1-based index of the grasp waypoint.
  int graspWaypoint() const { return grasp_; }
  /// Number of waypoint entries, 6 (M - 1) (the leading part of z).
  int waypointEntries() const { return kWaypointDim * waypoints(); }
  /// Size of z, 7 M - 6.
  int size() const { return waypointEntries() + pieces_; }
  /// Offset of duration T_1 in z.
  int durationOffset() const { return waypointEntries(); }

  /// Waypoint i (0-based, i < M - 1), 6 entries.
  template <class V>
  auto waypoint(V& z, int i) const {
    return z.template segment<kWaypointDim>(kWaypointDim * i);
  }
  /// The platform part of waypoint i, 3 entries [m].
  template <class V>
  auto platform(V& z, int i) const {
    return z.template segment<3>(kWaypointDim * i);
  }
  /// The end-effector part of waypoint i (in F_D), 3 entries [m].
  template <class V>
  auto endEffector(V& z, int i) const {
    return z.template segment<3>(kWaypointDim * i + 3);
  }
  /// All waypoint entries.
  template <class V>
  auto waypointPart(V& z) const {
    return z.head(waypointEntries());
  }
  /// The M durations [s].
  template <class V>
  auto durations(V& z) const {
    return z.segment(durationOffset(), pieces_);
  }
  /// Duration T_{i+1} (0-based i) [s].
  template <class V>
  auto& duration(V& z, int i) const {
    return z[durationOffset() + i];
  }
  /// True when entry k of z is a duration.
  bool isDuration(int k) const { return k >= durationOffset(); }
  /// True when entry k is a platform coordinate (false for end-effector entries and durations).
  bool isPlatform(int k) const { return k < durationOffset() && k % kWaypointDim < 3; }
  /// The grasp time t_g of z [s] (traj::graspTime).
  double graspTime(const VecX& z) const { return traj::graspTime(durations(z), grasp_); }

 private:
  int pieces_;
  int grasp_;
};

}  // namespace talon::traj
