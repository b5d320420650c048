#include "talon/view/viewer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/flatness.h"
#include "talon/sim/report.h"

namespace talon::view {

namespace {

using Json = nlohmann::ordered_json;

Json vec(const Vec3& v) {
  return Json::array({v.x(), v.y(), v.z()});
}

/// Replaces the line holding @p marker with @p content; throws if it is not there once.
std::string replaceMarker(const std::string& page, const std::string& marker,
                          const std::string& content) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos || page.find(marker, at + 1) != std::string::npos)
    throw InputError("viewer template: needs exactly one line '" + marker + "'");
  return page.substr(0, at) + content + page.substr(at + marker.size());
}

/// @p json with every '<' written as \u003c (a '<' can only stand in a JSON string, where the
/// escape means the same): no "</script" or "<!--" can end or derail its <script> element.
std::string jsonScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size() + 64);
  for (const char ch : json) {
    if (ch == '<')
      out += "\\u003c";
    else
      out += ch;
  }
  return out;
}

/// @p text with every "</" written as "<\/", so it cannot end its <script> element (the same
/// characters in JavaScript string literals).
std::string scriptSafe(const std::string& text) {
  std::string out;
  out.reserve(text.size() + 64);
  for (std::size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') out += '\\';
  }
  return out;
}

}  // namespace

std::vector<RobotPose> plannedPoses(const planner::Pipeline& pipeline,
                                    const planner::TrajectoryFile& file,
                                    const sim::SimSettings& sim) {
  const robot::RobotParams& robot = pipeline.robot();
  const robot::FlatnessMap flatness(robot.platform.mass_kg, robot.platform.gravity_m_s2);
  const robot::DeltaArm arm(robot.delta);
  const traj::SampledTrajectory& s = file.reference;
  const double lead = sim.gripperLeadS(robot.gripper.open_m, pipeline.scene().object.size_m.y());
  const double t_close = s.grasp_time_s - lead;
  std::vector<RobotPose> poses(s.size());
  for (int k = 0; k < s.size(); ++k) {
    RobotPose& p = poses[k];
    p.t = s.time(k);
    p.p_W = s.p_b[k];
    p.R_WB = flatness.forward(s.a_b[k], s.j_b[k]).R_WB;
    p.joints_rad = arm.inverse(s.p_D[k]).joints_rad;
    p.gripper = lead > 0.0 ? std::clamp((p.t - t_close) / lead, 0.0, 1.0)
                           : (p.t >= s.grasp_time_s ? 1.0 : 0.0);
  }
  return poses;
}

std::vector<RobotPose> flownPoses(const scene::Scene& scene, const std::vector<sim::LogRow>& log,
                                  const robot::RobotParams& robot) {
  // Closure is the finger travel from open; 1 is the pads on the object's faces.
  const double travel = std::max(robot.gripper.open_m - 0.5 * scene.object.size_m.x(), 1e-6);
  std::vector<RobotPose> poses(log.size());
  for (std::size_t k = 0; k < log.size(); ++k) {
    RobotPose& p = poses[k];
    p.t = log[k].t;
    p.p_W = log[k].p_W;
    p.R_WB = log[k].R_WB;
    p.joints_rad = log[k].joints;
    p.gripper = std::clamp(log[k].gripper / travel, 0.0, 1.0);
    p.object_W = log[k].object_W;
  }
  return poses;
}

Json trackJson(const robot::RobotParams& robot, const std::vector<RobotPose>& poses) {
  const robot::DeltaArm arm(robot.delta);
  const Vec3 p_B_D = robot.platform.p_B_D_m;
  const Vec3 tool(0.0, 0.0, robot.delta.tool_z_m);
  Json t = Json::array(), platform = Json::array(), quat = Json::array(), shoulders = Json::array(),
       elbows = Json::array(), wrists = Json::array(), ee = Json::array(), gripper = Json::array(),
       object = Json::array();
  bool has_object = !poses.empty() && poses.front().object_W.has_value();
  for (const RobotPose& p : poses) {
    const auto world = [&](const Vec3& x_D) -> Vec3 { return p.p_W + p.R_WB * (p_B_D + x_D); };
    const robot::DeltaFkResult fk = arm.forward(p.joints_rad);
    // An unreachable pose (a logged instant past a crash) keeps the home point for the plate.
    const Vec3 ee_D = fk.reachable ? fk.p_D_m : robot.delta.home_D_m;
    const Vec3 plate_D = ee_D - tool;
    Json s = Json::array(), e = Json::array(), w = Json::array();
    for (int i = 0; i < 3; ++i) {
      const Vec3 b = arm.shoulder(i);
      const Vec3 u = b.normalized();
      s.push_back(vec(world(b)));
      e.push_back(vec(world(arm.elbow(i, p.joints_rad[i]))));
      w.push_back(vec(world(plate_D + robot.delta.effector_radius_m * u)));
    }
    const Eigen::Quaterniond q(p.R_WB);
    t.push_back(p.t);
    platform.push_back(vec(p.p_W));
    quat.push_back(Json::array({q.w(), q.x(), q.y(), q.z()}));
    shoulders.push_back(s);
    elbows.push_back(e);
    wrists.push_back(w);
    ee.push_back(vec(world(ee_D)));
    gripper.push_back(p.gripper);
    if (has_object) object.push_back(vec(*p.object_W));
  }
  Json j = {{"t", t},           {"platform", platform}, {"quat", quat}, {"shoulders", shoulders},
            {"elbows", elbows}, {"wrists", wrists},     {"ee", ee},     {"gripper", gripper}};
  if (has_object) j["object"] = object;
  return j;
}

Json robotJson(const robot::RobotParams& robot, double finger_closed_m) {
  return {{"arm_length_m", robot.rotors.arm_length_m},
          {"rotor_radius_m", 0.5 * robot.rotors.arm_length_m},
          {"body_radius_m", robot.delta.base_radius_m},
          {"plate_radius_m", robot.delta.effector_radius_m},
          {"finger_length_m", robot.delta.fingertip_below_grasp_m + 0.02},
          {"finger_open_m", robot.gripper.open_m},
          {"finger_closed_m", finger_closed_m}};
}

Json viewData(const planner::Pipeline& pipeline, const sim::SimSettings& sim,
              const ViewInput& input) {
  TALON_DEMAND(input.trajectory != nullptr, "viewData: no trajectory");
  const robot::RobotParams& robot = pipeline.robot();
  Json j;
  j["format"] = "talon-view";
  j["version"] = 1;
  j["title"] = input.title;
  j["grasp_time"] = input.trajectory->reference.grasp_time_s;
  j["scene"] = planner::sceneJson(pipeline.scene());
  // The task's: the boxes the condition places (the gate's bars, the basket) and the throw's
  // ball (held until t_g, then flown).
  const scene::Scene& scene = pipeline.scene();
  j["task"] = enumName(scene.task);
  j["events"] = Json::array();
  for (const char* name : scene::taskEventNames(scene.task))
    j["events"].push_back(name);
  j["task_boxes"] = Json::array();
  for (const scene::OrientedBox& b : scene.taskBoxes(input.trajectory->condition))
    j["task_boxes"].push_back(
        {{"center_W_m", {b.center_W_m.x(), b.center_W_m.y(), b.center_W_m.z()}},
         {"axes_W",
          {{b.R_W(0, 0), b.R_W(1, 0), b.R_W(2, 0)},
           {b.R_W(0, 1), b.R_W(1, 1), b.R_W(2, 1)},
           {b.R_W(0, 2), b.R_W(1, 2), b.R_W(2, 2)}}},
         {"half_m", {b.half_m.x(), b.half_m.y(), b.half_m.z()}}});
  if (scene.task == scene::TaskKind::kThrow) j["ball_radius_m"] = scene.basket.ball_radius_m;
  // What happens at t_g (the time button's label).
  j["key_time_name"] = scene::keyTimeName(scene.task);
  j["robot"] =
      robotJson(robot, scene.task == scene::TaskKind::kThrow ? scene.basket.ball_radius_m
                                                             : 0.5 * scene.object.size_m.x());
  j["planned"] = trackJson(robot, plannedPoses(pipeline, *input.trajectory, sim));
  j["flown"] = input.rollout != nullptr
                   ? trackJson(robot, flownPoses(pipeline.scene(), *input.rollout, robot))
                   : Json();
  if (input.outcome != nullptr) {
    Json o;
    for (const char* key : scene::taskEventNames(pipeline.scene().task))
      if (input.outcome->contains(key)) o[key] = (*input.outcome)[key].get<bool>();
    for (const char* key : {"failure", "detail"})
      if (input.outcome->contains(key)) o[key] = (*input.outcome)[key].get<std::string>();
    j["outcome"] = o;
  } else {
    j["outcome"] = Json();
  }
  return j;
}

std::string rolloutMismatch(const traj::SampledTrajectory& reference,
                            const robot::RobotParams& robot, const scene::Scene& scene,
                            const std::vector<sim::LogRow>& log) {
  if (reference.size() < 2) return "the trajectory has fewer than 2 samples";
  if (log.size() < 2) return fmt::format("it has {} row(s), a rollout has at least 2", log.size());
  // The log's own grid: one row per reference-rate instant (sim settings reference_rate_hz, at
  // most 1000 Hz), times written with 3 decimals, so two neighbours' spacing may differ from
  // the first spacing by up to 1 ms.
  const double step = log[1].t - log[0].t;
  if (!(step >= kRolloutMinStepS) || !(step <= kRolloutMaxStepS))
    return fmt::format("its rows are {:.4f} s apart, outside [{}, {}] s", step, kRolloutMinStepS,
                       kRolloutMaxStepS);
  // The grasp's object starts on its table (the throw's ball and the place's box start in the
  // gripper).
  if (const double d = (log.front().object_W - scene.object.center_W_m).norm();
      scene.hasObject() && !scene.carriedBeforeKeyTime() && !(d <= kRolloutObjectStartM))
    return fmt::format(
        "its object starts {:.3g} m from the scene's object (a rollout in another "
        "scene?)",
        d);
  const double end = reference.duration();
  double reach = kRolloutMaxReachM;
  for (const Vec3& p_D : reference.p_D)
    reach = std::max(reach, p_D.norm() + kRolloutMaxReachM);
  int within = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const sim::LogRow& row = log[i];
    if (i > 0 && !(std::abs(row.t - log[i - 1].t - step) <= kRolloutTimeRoundingS))
      return fmt::format(
          "its row at t = {:.3f} s is off its own grid ({:.4f} s after the last, "
          "the rows are {:.4f} s apart)",
          row.t, row.t - log[i - 1].t, step);
    if (!(row.t >= -kRolloutMaxSettleS) || !(row.t <= end + kRolloutMaxHoldS))
      return fmt::format(
          "it has a row at t = {:.3f} s, outside [-{}, {:.2f}] s (the settle phase "
          "before, the trajectory's {:.2f} s and the hover after it)",
          row.t, kRolloutMaxSettleS, end + kRolloutMaxHoldS, end);
    // The platform reference the simulator tracks at t.
    const Vec3 p_ref = reference.at(reference.p_b, row.t);
    const bool moving = row.t > 0.0 && row.t < end;
    const double speed = moving ? reference.at(reference.v_b, row.t).norm() : 0.0;
    // 6 decimals of position, and t's 3 decimals times the reference speed.
    const double tolerance = kRolloutPositionRoundingM + kRolloutTimeRoundingS * speed;
    const double d = (row.p_ref_W - p_ref).cwiseAbs().maxCoeff();
    if (!(d <= tolerance))
      return fmt::format(
          "its platform reference at t = {:.3f} s is {:.3g} m from this trajectory's (a rollout of "
          "another trajectory?)",
          row.t, d);
    // What was flown: the simulator ends a rollout whose platform leaves a sphere of
    // 100 m about the origin; each end effector stays within the arm's reach of its platform.
    for (const auto& [where, p] :
         {std::pair{"platform", &row.p_W}, std::pair{"object", &row.object_W}})
      if (!(p->norm() <= kRolloutMaxDistanceM))
        return fmt::format(
            "its {} at t = {:.3f} s is {:.3g} m from the origin, beyond the "
            "simulator's {} m",
            where, row.t, p->norm(), kRolloutMaxDistanceM);
    for (const auto& [where, ee, base] :
         {std::tuple{"end effector", &row.ee_W, &row.p_W},
          std::tuple{"planned end effector", &row.ee_ref_W, &row.p_ref_W}})
      if (!((*ee - *base).norm() <= reach))
        return fmt::format(
            "its {} at t = {:.3f} s is {:.3g} m from its platform, beyond the "
            "arm's reach ({:.2f} m)",
            where, row.t, (*ee - *base).norm(), reach);
    // What the robot can do.
    const robot::DeltaArmParams& arm = robot.delta;
    const double thrust_max = 4.0 * robot.rotors.thrust_max_n + kRolloutThrustMarginN;
    const struct {
      const char* what;
      double value, lo, hi;
    } ranges[] = {
        {"servo angle 0 [rad]", row.joints[0], arm.joint_min_rad - kRolloutJointMarginRad,
         arm.joint_max_rad + kRolloutJointMarginRad},
        {"servo angle 1 [rad]", row.joints[1], arm.joint_min_rad - kRolloutJointMarginRad,
         arm.joint_max_rad + kRolloutJointMarginRad},
        {"servo angle 2 [rad]", row.joints[2], arm.joint_min_rad - kRolloutJointMarginRad,
         arm.joint_max_rad + kRolloutJointMarginRad},
        {"finger closure [m]", row.gripper, -kRolloutGripperMarginM,
         robot.gripper.open_m + kRolloutGripperMarginM},
        {"tilt [deg]", row.tilt_deg, 0.0, 180.0},
        {"collective thrust [N]", row.thrust_n, -kRolloutThrustMarginN, thrust_max},
    };
    for (const auto& r : ranges)
      if (!(r.value >= r.lo && r.value <= r.hi))
        return fmt::format(
            "its {} at t = {:.3f} s is {:.4g}, outside what the robot can do "
            "[{:.4g}, {:.4g}]",
            r.what, row.t, r.value, r.lo, r.hi);
    if (row.t >= 0.0 && row.t <= end) ++within;
  }
  if (within == 0) return "it has no instant of this trajectory's duration";
  return "";
}

std::string viewPage(const std::string& template_html, const std::string& bundle_js,
                     const nlohmann::ordered_json& data) {
  // The bundle is code: a "<!--" in it (then "<script") would put the HTML parser into a state
  // no escape of "</" helps with; the build's bundle has none, and another is refused.
  if (bundle_js.find("<!--") != std::string::npos)
    throw InputError("viewer bundle: contains '<!--', which cannot be inlined into a page safely");
  // Invalid UTF-8 (a title or a file name) is replaced, not an error.
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string page = replaceMarker(
      template_html, "<!-- TALON_VIEWER_DATA -->",
      "<script id=\"talon-data\" type=\"application/json\">" + jsonScriptSafe(json) + "</script>");
  return replaceMarker(page, "<!-- TALON_VIEWER_SCRIPT -->",
                       "<script>" + scriptSafe(bundle_js) + "</script>");
}

namespace {
std::string firstExisting(const std::string& installed, const char* built, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(installed, ec)) return installed;
  if (built[0] != '\0' && std::filesystem::is_regular_file(built, ec)) return built;
  throw InputError(fmt::format(
      "the viewer's {} is missing ({}{}{}): build Talon with npm available (web/CMakeLists.txt)",
      what, installed, built[0] != '\0' ? " or " : "", built));
}
}  // namespace

std::string viewerTemplatePath() {
  return firstExisting(dataPath("web/template.html"), TALON_VIEWER_TEMPLATE, "page template");
}

std::string viewerBundlePath() {
  return firstExisting(dataPath("web/viewer.bundle.js"), TALON_VIEWER_BUNDLE, "three.js bundle");
}

std::string pageOf(const planner::Pipeline& pipeline, const sim::SimSettings& sim,
                   const ViewFiles& files, std::string* summary) {
  const planner::TrajectoryFile trajectory =
      planner::readTrajectoryFile(files.trajectory, pipeline);
  std::vector<sim::LogRow> log;
  if (!files.rollout.empty()) {
    log = sim::readLogCsv(files.rollout);
    if (const std::string why =
            rolloutMismatch(trajectory.reference, pipeline.robot(), pipeline.scene(), log);
        !why.empty())
      throw InputError(files.rollout + ": not a rollout of " + files.trajectory + ": " + why);
  }
  const nlohmann::json outcome =
      files.outcome.empty() ? nlohmann::json() : sim::readOutcomeFile(files.outcome);
  if (!files.outcome.empty() && outcome["trajectory_checksum"].get<std::string>() !=
                                    planner::trajectoryChecksum(trajectory.condition, trajectory.z))
    throw InputError(files.outcome + ": not an outcome of " + files.trajectory +
                     " (its trajectory_checksum is another trajectory's)");
  ViewInput input;
  input.title = !files.title.empty() ? files.title : files.trajectory;
  input.trajectory = &trajectory;
  input.rollout = files.rollout.empty() ? nullptr : &log;
  input.outcome = files.outcome.empty() ? nullptr : &outcome;
  if (summary != nullptr)
    *summary = fmt::format("{} planned samples{}", trajectory.reference.size(),
                           log.empty() ? "" : fmt::format(", {} flown", log.size()));
  return viewPage(readFile(viewerTemplatePath()), readFile(viewerBundlePath()),
                  viewData(pipeline, sim, input));
}

nlohmann::ordered_json referenceTrackJson(const std::vector<sim::LogRow>& log) {
  using Json = nlohmann::ordered_json;
  const auto vec = [](const Vec3& p) { return Json::array({p.x(), p.y(), p.z()}); };
  Json t = Json::array(), platform = Json::array(), ee = Json::array();
  for (const sim::LogRow& row : log) {
    t.push_back(row.t);
    platform.push_back(vec(row.p_ref_W));
    ee.push_back(vec(row.ee_ref_W));
  }
  return {{"t", t}, {"platform", platform}, {"ee", ee}};
}

nlohmann::ordered_json movingViewData(
    const planner::Pipeline& pipeline, const std::vector<sim::LogRow>& log,
    const std::vector<std::pair<double, sim::Reference>>& switches, const std::string& title,
    const sim::Outcome& outcome) {
  using Json = nlohmann::ordered_json;
  const auto vec = [](const Vec3& p) { return Json::array({p.x(), p.y(), p.z()}); };
  const scene::Scene& scene = pipeline.scene();
  const robot::RobotParams& robot = pipeline.robot();
  Json j;
  j["format"] = "talon-view";
  j["version"] = 1;
  j["title"] = title;
  const double grasp_time = switches.empty() ? 0.0 : switches.back().second.grasp_time_s;
  j["grasp_time"] = grasp_time;
  j["scene"] = planner::sceneJson(scene);
  j["task"] = enumName(scene.task);
  const auto names = scene::taskEventNames(scene.task);
  j["events"] = Json::array({names[0], names[1], names[2]});
  j["task_boxes"] = Json::array();
  j["key_time_name"] = scene::keyTimeName(scene.task);
  j["robot"] = robotJson(robot, 0.5 * scene.object.size_m.y());
  j["planned"] = referenceTrackJson(log);
  j["flown"] = trackJson(robot, flownPoses(scene, log, robot));
  constexpr int kEvery = 3;             // every third sample (30 ms at 100 Hz)
  constexpr double kAfterGraspS = 0.3;  // drawn this long past each plan's grasp
  j["replans"] = Json::array();
  for (const auto& [handed, ref] : switches) {
    const std::vector<Vec3> points = pipeline.model().endEffectorPositions(ref);
    const int from = std::min(ref.size() - 1, static_cast<int>(std::ceil(handed * ref.rate_hz)));
    const int to =
        std::min(ref.size() - 1, static_cast<int>((ref.grasp_time_s + kAfterGraspS) * ref.rate_hz));
    Json path = Json::array();
    for (int k = from; k <= to; k += kEvery)
      path.push_back(vec(points[k]));
    j["replans"].push_back({{"t", handed}, {"ee", path}});
  }
  j["outcome"] = {{names[0], outcome.events[0]},
                  {names[1], outcome.events[1]},
                  {names[2], outcome.events[2]},
                  {"failure", sim::failureName(outcome.failure)}};
  return j;
}

}  // namespace talon::view
