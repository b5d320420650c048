#include "talon/mission/view.h"

#include <fmt/format.h>

#include "talon/core/file_io.h"
#include "talon/planner/trajectory_file.h"
#include "talon/view/viewer.h"

namespace talon::mission {

namespace {
using Json = nlohmann::ordered_json;
Json vec(const Vec3& p) {
  return Json::array({p.x(), p.y(), p.z()});
}
}  // namespace

Json missionViewData(const robot::RobotParams& robot, const Mission& mission,
                     const MissionReport& report, const std::vector<sim::LogRow>& log,
                     const ObjectPaths& paths, const std::string& title) {
  // The world as a scene (its "object" is not drawn: the mission's objects are).
  const scene::Scene world = withWorld(mission);
  Json scene = planner::sceneJson(world);
  scene.erase("object");
  const scene::ObjectSpec& first = mission.objects.front().spec;
  Json j;
  j["format"] = "talon-view";
  j["version"] = 1;
  j["title"] = title;
  j["grasp_time"] = nullptr;
  j["scene"] = scene;
  j["task"] = "mission";
  j["events"] = Json::array({"success"});
  j["task_boxes"] = Json::array();
  j["key_time_name"] = "";
  j["robot"] = view::robotJson(robot, 0.5 * first.size_m.x());
  // The reference as the planned path; the flown robot as the rollout (no single object).
  j["planned"] = view::referenceTrackJson(log);
  scene::Scene carried = world;
  carried.object = first;
  std::vector<view::RobotPose> poses = view::flownPoses(carried, log, robot);
  for (view::RobotPose& p : poses)
    p.object_W.reset();
  j["flown"] = view::trackJson(robot, poses);
  j["legs"] = Json::array();
  for (const LegReport& l : report.legs)
    j["legs"].push_back({{"leg", l.leg + 1},
                         {"kind", enumName(l.kind)},
                         {"object", l.object},
                         {"t_start", l.t_start_s},
                         {"t_end", l.t_start_s + l.duration_s},
                         {"success", l.success}});
  j["objects_t"] = paths.t;
  j["objects"] = Json::array();
  for (std::size_t i = 0; i < mission.objects.size() && i < paths.centres.size(); ++i) {
    Json centres = Json::array();
    for (const Vec3& c : paths.centres[i])
      centres.push_back(vec(c));
    j["objects"].push_back({{"name", mission.objects[i].name},
                            {"half_extents_m", vec(0.5 * mission.objects[i].spec.size_m)},
                            {"centres", centres}});
  }
  j["outcome"] = {{"success", report.success()},
                  {"failure", report.success() ? std::string("none")
                                               : fmt::format("leg {} {}", report.failed_leg + 1,
                                                             report.legs.back().failure)}};
  return j;
}

std::string missionPage(const nlohmann::ordered_json& data) {
  return view::viewPage(readFile(view::viewerTemplatePath()), readFile(view::viewerBundlePath()),
                        data);
}

}  // namespace talon::mission
