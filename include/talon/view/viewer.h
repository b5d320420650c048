/// @file
/// The browser viewer (`talon view`): one self-contained HTML page per trajectory. The page is
/// web/template.html with the three.js bundle (web/, bundled at build time) and the data of
/// this file inlined, so it opens offline. The data is computed here, from the library's own
/// kinematics: per sample the platform pose (flatness for the plan, the logged attitude for a
/// rollout), the delta arm's shoulders, elbows and plate joints (IK for the plan, FK of the
/// logged servo angles for a rollout) and the end effector.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "talon/planner/trajectory_file.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/settings.h"
#include "talon/sim/simulator.h"

namespace talon::view {

/// The platform pose, arm joint angles and gripper closure of one instant.
struct RobotPose {
  double t = 0.0;                  ///< trajectory time [s]
  Vec3 p_W = Vec3::Zero();         ///< platform position [m]
  Mat3 R_WB = Mat3::Identity();    ///< attitude
  Vec3 joints_rad = Vec3::Zero();  ///< servo angles [rad]
  double gripper = 0.0;            ///< closure, 0 = open .. 1 = closed on the object
  std::optional<Vec3> object_W;    ///< the object (rollouts; else it stays on the table)
};

/// The poses of a planned trajectory at its sample rate: attitude from flatness, joints from IK
/// of the end-effector samples, the gripper closing over SimSettings::gripperLeadS before t_g.
std::vector<RobotPose> plannedPoses(const planner::Pipeline& pipeline,
                                    const planner::TrajectoryFile& file,
                                    const sim::SimSettings& sim);
/// The poses of a rollout log (sim::readLogCsv).
std::vector<RobotPose> flownPoses(const scene::Scene& scene, const std::vector<sim::LogRow>& log,
                                  const robot::RobotParams& robot);

/// One track of the page: per pose the platform, quaternion, shoulders, elbows, plate joints
/// and end effector in the world frame (FK of the joint angles), plus gripper and object.
nlohmann::ordered_json trackJson(const robot::RobotParams& robot,
                                 const std::vector<RobotPose>& poses);

/// The page's robot: rotor arms and radii, the delta's body and plate, the fingers' length and
/// their opening, and their closure on the payload (@p finger_closed_m, half its width) [m].
nlohmann::ordered_json robotJson(const robot::RobotParams& robot, double finger_closed_m);

/// Everything the page shows (`"format": "talon-view"`).
struct ViewInput {
  std::string title;
  const planner::TrajectoryFile* trajectory = nullptr;  ///< the plan (required)
  const std::vector<sim::LogRow>* rollout = nullptr;    ///< a flown log (optional)
  const nlohmann::json* outcome = nullptr;              ///< its outcome file (optional)
};
nlohmann::ordered_json viewData(const planner::Pipeline& pipeline, const sim::SimSettings& sim,
                                const ViewInput& input);

/// The reference a rollout log records (its p_ref and ee_ref per row) as the page's "planned"
/// track: t, platform and end effector (a mission's legs, a replanned flight).
nlohmann::ordered_json referenceTrackJson(const std::vector<sim::LogRow>& log);

/// The page of a moving-object flight (issue 25; "format": "talon-view"): the reference flown
/// (its last form) as the planned path, the rollout @p log with the object moving as flown, and
/// under "replans" each reference switched in (@p switches: handed over at time t) as its
/// end-effector path from the switch to shortly after its grasp, which the page shows from its
/// switch on, fading as the next ones replace it.
nlohmann::ordered_json movingViewData(
    const planner::Pipeline& pipeline, const std::vector<sim::LogRow>& log,
    const std::vector<std::pair<double, sim::Reference>>& switches, const std::string& title,
    const sim::Outcome& outcome);

/// The bounds of rolloutMismatch: the rows' spacing [s] (the simulator's reference rate is
/// 1..1000 Hz), the CSV's rounding of times [s] and positions [m], the settle phase before the
/// trajectory and the hover after it [s] (sim settings settle_s, hover_after_s: at most 10 s
/// each; a minute allowed after the end), the simulator's runaway sphere [m] and the margin of
/// the arm's reach over its planned p_D [m].
inline constexpr double kRolloutMinStepS = 0.0009;
inline constexpr double kRolloutMaxStepS = 1.001;
inline constexpr double kRolloutTimeRoundingS = 1.001e-3;  // 1 ms and the decimals' binary form
inline constexpr double kRolloutPositionRoundingM = 1.0e-5;
inline constexpr double kRolloutMaxSettleS = 10.5;
inline constexpr double kRolloutMaxHoldS = 60.0;
inline constexpr double kRolloutMaxDistanceM = sim::kRunawayRadiusM + 1.0;  // and one step
inline constexpr double kRolloutMaxReachM = 1.0;
/// How far a logged servo angle may lie beyond the robot's joint range [rad]: the simulator's
/// hinge limits are sim::kHingeLimitMarginRad wider, and soft, so 0.1 rad more.
inline constexpr double kRolloutJointMarginRad = sim::kHingeLimitMarginRad + 0.1;
/// How far a logged finger closure [m] and thrust [N] may lie outside their ranges (the CSV's
/// rounding and the slide limit's softness).
inline constexpr double kRolloutGripperMarginM = 1e-3;
inline constexpr double kRolloutThrustMarginN = 1e-3;
/// How far the object's first logged position may be from the scene's object centre [m].
inline constexpr double kRolloutObjectStartM = 0.05;

/// Why @p log is not a rollout of @p reference ("" when it is). Every row is checked: the rows
/// lie on one grid of their own (a constant spacing, to the CSV's rounding of t), every time is
/// within the settle phase, the trajectory or the hover after it, the platform reference of
/// every row is the trajectory's at that time (its samples interpolated as the simulator does,
/// to the CSV's rounding), the flown platform and object stay inside the simulator's 100 m
/// sphere, and each end effector (flown and planned) within the arm's reach of its platform
/// (the farthest planned p_D plus kRolloutMaxReachM for the arm's base offset and the fingers).
/// What was flown is what @p robot can do: servo angles within its joint range (and the
/// simulator's 0.2 rad of soft-limit margin, kRolloutJointMarginRad), finger closure within
/// [0, gripper.open_m], tilt within [0, 180] deg, collective thrust within [0, 4 thrust_max_n]
/// (the log reader, sim::readLogCsv, checks the format: finite cells, increasing times, 0 to 2
/// finger contacts, unit quaternions). The object starts where @p scene puts it (its first row
/// within kRolloutObjectStartM of the scene's object, which covers the simulator's placement
/// and perception offsets of at most 1.5 cm). At least one row lies within the trajectory's
/// duration.
std::string rolloutMismatch(const traj::SampledTrajectory& reference,
                            const robot::RobotParams& robot, const scene::Scene& scene,
                            const std::vector<sim::LogRow>& log);

/// The page: @p template_html with its marker lines replaced by the data and the script, each
/// escaped so that neither can close its script element (every '<' of the JSON is \u003c;
/// invalid UTF-8 is replaced). Throws InputError when a marker is missing or the bundle holds
/// "<!--".
std::string viewPage(const std::string& template_html, const std::string& bundle_js,
                     const nlohmann::ordered_json& data);

/// The files `talon view` draws.
struct ViewFiles {
  std::string trajectory;  ///< the trajectory file (required)
  std::string rollout;     ///< its rollout log (may be empty)
  std::string outcome;     ///< the rollout's outcome file (may be empty)
  std::string title;       ///< the page title (empty: the trajectory file)
};
/// The page of @p files: the trajectory is read and checked as the simulator reads it, the log
/// must be a rollout of it (rolloutMismatch), the outcome an outcome file; InputError naming
/// the file otherwise. @p summary (may be null) receives "N planned samples, M flown".
std::string pageOf(const planner::Pipeline& pipeline, const sim::SimSettings& sim,
                   const ViewFiles& files, std::string* summary = nullptr);

/// The template and bundle files: dataPath("web/...") of an installed tree, else the build
/// tree's (TALON_VIEWER_BUNDLE / TALON_VIEWER_TEMPLATE). Throws InputError naming the missing
/// file (e.g. a build without npm).
std::string viewerTemplatePath();
std::string viewerBundlePath();

}  // namespace talon::view
