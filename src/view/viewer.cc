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
  j["robot"] = {{"arm_length_m", robot.rotors.arm_length_m},
                {"rotor_radius_m", 0.5 * robot.rotors.arm_length_m},
                {"body_radius_m", robot.delta.base_radius_m},
                {"plate_radius_m", robot.delta.effector_radius_m},
                {"finger_length_m", robot.delta.fingertip_below_grasp_m + 0.02},
                {"finger_open_m", robot.gripper.open_m},
                {"finger_closed_m", 0.5 * pipeline.scene().object.size_m.x()}};
  j["planned"] = trackJson(robot, plannedPoses(pipeline, *input.trajectory, sim));
  j["flown"] = input.rollout != nullptr
                   ? trackJson(robot, flownPoses(pipeline.scene(), *input.rollout, robot))
                   : Json();
  if (input.outcome != nullptr) {
    Json o;
    for (const char* key : {"contact", "lift", "complete"})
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
                            const std::vector<sim::LogRow>& log) {
  const double tolerance = 1e-5;  // the log keeps 6 decimals [m]
  int compared = 0;
  for (const sim::LogRow& row : log) {
    if (row.t < 0.0) continue;  // the settle phase holds the start
    const long k = std::lround(row.t * reference.rate_hz);
    if (k >= reference.size()) {
      if (row.t > reference.duration() + 60.0)
        return fmt::format("the log runs to t = {:.2f} s, the trajectory lasts {:.2f} s", row.t,
                           reference.duration());
      continue;  // the hold after the end
    }
    if (std::abs(k / reference.rate_hz - row.t) > 1e-6) continue;
    const double d = (row.p_ref_W - reference.p_b[k]).cwiseAbs().maxCoeff();
    if (d > tolerance)
      return fmt::format(
          "its platform reference at t = {:.2f} s is {:.3f} m from this trajectory's (a rollout of "
          "another trajectory?)",
          row.t, d);
    ++compared;
  }
  if (compared == 0) return "it has no instant of this trajectory's duration";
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
    if (const std::string why = rolloutMismatch(trajectory.reference, log); !why.empty())
      throw InputError(files.rollout + ": not a rollout of " + files.trajectory + ": " + why);
  }
  const nlohmann::json outcome =
      files.outcome.empty() ? nlohmann::json() : sim::readOutcomeFile(files.outcome);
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

}  // namespace talon::view
