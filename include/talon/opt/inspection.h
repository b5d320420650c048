/// @file
/// Re-checks an optimized trajectory on a fine uniform re-sampling (e.g. 1 ms), independent of
/// the optimizer's sample points, and decides whether it is "usable": end-effector
/// position error at t_g <= 1 cm, velocity error <= 0.1 m/s, thrust-direction error <= 5 deg,
/// every limit within 2 %, no collision.
#pragma once

#include <string>

#include "talon/opt/optimizer.h"
#include "talon/opt/problem.h"

namespace talon::opt {

/// Thresholds of "usable".
struct UsableCriteria {
  double position_m = 0.01;           ///< end-effector position error at t_g [m]
  double velocity_m_s = 0.1;          ///< end-effector velocity error at t_g [m/s]
  double thrust_direction_deg = 5.0;  ///< thrust-direction error at t_g [deg]
  double limit_tolerance = 0.02;      ///< every limit may be exceeded by this fraction
  /// After t_g the carried object's bottom may dip this far below the table top while the
  /// grasp's downward velocity reverses (the pads slide down the box; it rests on the table) [m].
  double carried_tolerance_m = 0.01;
};

/// What the re-sampling found. Ratios are value / limit (<= 1 within the limit); clearances
/// are distances beyond the physical contact (>= 0 = no collision; the planner's safety
/// margin is not included).
struct TrajectoryReport {
  GraspErrors grasp;              ///< errors at t_g
  double grasp_time_s = 0.0;      ///< t_g [s]
  double duration_s = 0.0;        ///< total duration [s]
  double speed_ratio = 0.0;       ///< max ||v_b|| / v_max
  double thrust_max_ratio = 0.0;  ///< max n / n_max
  double thrust_min_ratio = 0.0;  ///< max n_min / n
  double tilt_ratio = 0.0;        ///< max tilt / tilt_max
  double body_rate_ratio = 0.0;   ///< max ||omega_xy|| / omega_max
  double servo_rate_ratio = 0.0;  ///< max |thetadot_i| / thetadot_max
  double joint_limit_excess =
      0.0;                    ///< max excess beyond the joint limits / joint range (<= 0 inside)
  bool arm_reachable = true;  ///< the arm's IK has a solution at every sample
  double platform_clearance_m = 0.0;   ///< min distance of the platform sphere to tables/obstacles
  double arm_clearance_m = 0.0;        ///< min distance of the arm-midpoint sphere
  double ee_table_clearance_m = 0.0;   ///< min height of the fingertips above the tables
  double ee_object_clearance_m = 0.0;  ///< min (distance into the object allowed - actual)
  double ground_clearance_m =
      0.0;  ///< min clearance of platform sphere and end effector to the ground
  double worst_limit_ratio = 0.0;  ///< max of the ratios above
  bool usable = false;             ///< every criterion holds
  std::string failure;             ///< the first criterion that fails ("" if usable)
};

/// Re-samples z every @p dt_s seconds (and at t_g) and checks it.
TrajectoryReport inspect(const WholeBodyProblem& problem, const VecX& z, double dt_s = 1e-3,
                         const UsableCriteria& criteria = {});

}  // namespace talon::opt
