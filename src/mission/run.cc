#include "talon/mission/run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/planner/trajectory_file.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"

namespace talon::mission {

namespace {

int objectIndex(const Mission& m, const std::string& name) {
  for (std::size_t i = 0; i < m.objects.size(); ++i)
    if (m.objects[i].name == name) return static_cast<int>(i);
  throw InternalError("flyMission: unknown object " + name);
}

// The perception error of leg @p leg: the profile's offset, drawn from its own stream of the
// mission's seed (sim::SceneSample's draw, as a single rollout's).
Vec2 perceptionOffset(const sim::SimSettings& settings, std::uint64_t seed, int leg) {
  const std::uint64_t stream = Rng::forStream(seed, 0x1E6000 + static_cast<std::uint64_t>(leg))
                                   .index(std::numeric_limits<std::uint64_t>::max());
  return sim::SceneSample::draw(settings, stream).offset_m;
}

// The three largest terms of a breakdown, "obstacle 812.3, time 40.1, energy 3.2".
std::string largestTerms(const opt::TermValues& terms) {
  std::vector<int> order(terms.size());
  for (std::size_t t = 0; t < terms.size(); ++t)
    order[t] = static_cast<int>(t);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return terms[a] > terms[b]; });
  std::string text;
  for (int k = 0; k < 3 && k < static_cast<int>(order.size()); ++k)
    text += fmt::format("{}{} {:.1f}", k > 0 ? ", " : "",
                        opt::termName(static_cast<opt::Term>(order[k])), terms[order[k]]);
  return text;
}

}  // namespace

int MissionReport::legsSucceeded() const {
  return static_cast<int>(
      std::count_if(legs.begin(), legs.end(), [](const LegReport& l) { return l.success; }));
}

MissionReport flyMission(const Mission& mission, const MissionFiles& files, std::uint64_t seed,
                         const MissionOptions& options) {
  const scene::Scene grasp = scene::loadScene(files.grasp.planner.scene);
  const scene::Scene place = scene::loadScene(files.place.planner.scene);
  if (grasp.task != scene::TaskKind::kGrasp || place.task != scene::TaskKind::kPlace)
    throw InputError(
        fmt::format("a mission's grasp scene ({}) must be a grasp and its place "
                    "scene ({}) a place",
                    files.grasp.planner.scene, files.place.planner.scene));
  const robot::RobotParams robot = robot::loadRobotParams(files.grasp.planner.robot);
  const sim::SimSettings settings = sim::loadSimSettings(files.grasp.sim);

  // The flight: the world (tables, trees) and every object where it rests at the start.
  const scene::Scene world = withWorld(mission);
  std::vector<sim::NamedObject> objects;
  for (const MissionObject& o : mission.objects)
    objects.push_back({o.name, o.spec});
  sim::MissionFlight flight(robot, world, objects, settings, seed);

  MissionReport report;
  report.name = mission.name;
  report.source = mission.source;
  report.seed = seed;
  report.legs_total = static_cast<int>(mission.legs.size());
  report.world = world;
  for (const MissionObject& o : mission.objects) {
    report.objects.push_back(o.name);
    report.objects_start_W.push_back(o.spec.center_W_m);
  }
  Vec3 start_W = mission.start_W_m;
  const int n = static_cast<int>(mission.legs.size());
  for (int k = 0; k < n; ++k) {
    const Leg& leg = mission.legs[k];
    const int self = objectIndex(mission, leg.object);
    // The world as the flight sees it now: every object where it is, the leg's own (when it
    // is grasped) with this leg's perception error.
    std::vector<Vec3> centres;
    for (std::size_t i = 0; i < objects.size(); ++i)
      centres.push_back(flight.objectCentre(static_cast<int>(i)));
    const Vec2 error = perceptionOffset(settings, seed, k);
    if (leg.kind == LegKind::kGrasp) centres[self] += Vec3(error.x(), error.y(), 0.0);
    std::vector<scene::Scene> scenes;
    for (int j = 0; j < n; ++j)
      scenes.push_back(legScene(mission, j, grasp, place, centres));

    LegReport r;
    r.leg = k;
    r.kind = leg.kind;
    r.object = leg.object;
    r.start_W = start_W;
    r.end_W = legEnd(mission, scenes, k);
    r.t_start_s = std::max(0.0, flight.simulatedS() - settings.settle_s);
    // A place is planned for the object where the grasp left it in the gripper (seen, as the
    // objects are; grasp.held_offset_m): the release point moves so that the object, not the
    // gripper, arrives over its target, and the planner keeps the object's bottom clear of the
    // crate's walls where it really is.
    const Vec3 in_hand = flight.objectCentre(self) - flight.toolPosition();
    r.in_hand_offset_m = in_hand.head<2>().norm();
    r.in_hand_tilt_deg = flight.objectTiltDeg(self);
    scene::Scene planned = scenes[k];
    if (leg.kind == LegKind::kPlace)
      planned.grasp.held_offset_m = Vec3(in_hand.x(), in_hand.y(), 0.0);
    r.key_W = planned.keyPoint();
    // Planned in its task's frame (scene::translated): the leg's scene moved so that its key
    // point is the task scene's; its local condition is the same in both.
    const scene::Scene& task = leg.kind == LegKind::kGrasp ? grasp : place;
    const Vec3 to_task = task.keyPoint() - r.key_W;
    const deploy::Session session(leg.kind == LegKind::kGrasp ? files.grasp : files.place,
                                  scene::translated(planned, to_task));
    const scene::Condition condition =
        session.pipeline().condition(r.start_W + to_task, r.end_W + to_task);
    const deploy::Deployment d = session.deploy(condition);
    r.planned = d.result.ok();
    r.calls = d.result.calls();
    r.planning_ms = d.result.timings.total_ms;
    report.planning_ms += r.planning_ms;
    if (!r.planned) {
      r.failure = "not_planned";
      r.detail = d.result.attempts.empty() ? std::string("no attempt")
                                           : d.result.attempts.back().rejection;
      if (d.plan.planned()) r.detail += " (" + largestTerms(d.plan.optimization.terms) + ")";
    } else {
      // Back to the world: the platform moves, the arm's points are the platform's.
      traj::SampledTrajectory ref = session.reference(d.plan.condition, d.plan.optimization.z);
      for (Vec3& p : ref.p_b)
        p -= to_task;
      r.duration_s = ref.duration();
      std::vector<sim::LogRow> rows;
      sim::RunOptions run;
      run.log = options.log != nullptr ? &rows : nullptr;
      if (options.observer || options.paths != nullptr) {
        const double t0 = r.t_start_s;
        run.observer = [&options, &flight, t0](const mjModel_* m, const mjData_* data, double t) {
          if (options.observer) options.observer(m, data, t0 + t);
          if (ObjectPaths* paths = options.paths) {
            paths->t.push_back(t0 + t);
            paths->centres.resize(flight.objects().size());
            for (std::size_t i = 0; i < flight.objects().size(); ++i)
              paths->centres[i].push_back(flight.objectCentre(static_cast<int>(i)));
          }
        };
      }
      r.outcome = flight.fly(ref, scenes[k], self,
                             leg.kind == LegKind::kGrasp ? error : Vec2::Zero(), k + 1 == n, run);
      r.flown = true;
      r.success = r.outcome.complete();
      r.failure = sim::failureName(r.outcome.failure);
      r.detail = r.outcome.detail;
      r.offset_m =
          leg.kind == LegKind::kGrasp ? r.outcome.ee_offset_at_touch_m : r.outcome.place_offset_m;
      report.flight_s = r.t_start_s + r.duration_s;
      if (options.log != nullptr)
        for (sim::LogRow row : rows) {
          row.t += r.t_start_s;
          options.log->push_back(row);
        }
    }
    report.legs.push_back(r);
    if (options.on_leg) options.on_leg(report.legs.back());
    if (!r.success) {
      report.failed_leg = k;
      break;
    }
    start_W = r.end_W;
  }
  for (std::size_t i = 0; i < objects.size(); ++i)
    report.objects_end_W.push_back(flight.objectCentre(static_cast<int>(i)));
  return report;
}

nlohmann::ordered_json missionJson(const MissionReport& r) {
  const auto v3 = [](const Vec3& p) {
    return nlohmann::ordered_json::array({p.x(), p.y(), p.z()});
  };
  nlohmann::ordered_json legs = nlohmann::ordered_json::array();
  for (const LegReport& l : r.legs) {
    nlohmann::ordered_json j = {{"leg", l.leg + 1},
                                {"kind", enumName(l.kind)},
                                {"object", l.object},
                                {"success", l.success},
                                {"offset_m", l.offset_m >= 0.0 ? nlohmann::ordered_json(l.offset_m)
                                                               : nlohmann::ordered_json(nullptr)},
                                {"planning_ms", l.planning_ms},
                                {"calls", l.calls},
                                {"failure", l.failure},
                                {"detail", l.detail},
                                {"t_start_s", l.t_start_s},
                                {"duration_s", l.duration_s},
                                {"start_W_m", v3(l.start_W)},
                                {"end_W_m", v3(l.end_W)},
                                {"key_W_m", v3(l.key_W)}};
    if (l.kind == LegKind::kPlace) {
      j["in_hand_offset_m"] = l.in_hand_offset_m;
      j["in_hand_tilt_deg"] = l.in_hand_tilt_deg;
    }
    if (l.flown) {
      j["events"] = nlohmann::ordered_json::object();
      const auto names = scene::taskEventNames(l.outcome.task);
      for (int e = 0; e < scene::kTaskEvents; ++e)
        j["events"][names[e]] = static_cast<bool>(l.outcome.events[e]);
      j["tracking_max_m"] = l.outcome.tracking_max_m;
    }
    legs.push_back(j);
  }
  nlohmann::ordered_json objects = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < r.objects.size() && i < r.objects_end_W.size(); ++i)
    objects[r.objects[i]] = {{"start_W_m", v3(r.objects_start_W[i])},
                             {"end_W_m", v3(r.objects_end_W[i])}};
  // The world as a trajectory file writes a scene's solids (planner::sceneJson).
  const nlohmann::ordered_json scene = planner::sceneJson(r.world);
  return {{"format", "talon-mission"},
          {"mission", r.name},
          {"source", r.source},
          {"seed", r.seed},
          {"legs", legs},
          {"success", r.success()},
          {"legs_total", r.legs_total},
          {"legs_succeeded", r.legsSucceeded()},
          {"failed_leg", r.failed_leg >= 0 ? nlohmann::ordered_json(r.failed_leg + 1)
                                           : nlohmann::ordered_json(nullptr)},
          {"flight_s", r.flight_s},
          {"planning_ms", r.planning_ms},
          {"objects", objects},
          {"world", {{"tables", scene["tables"]}, {"obstacles", scene["obstacles"]}}}};
}

std::string missionSummary(const MissionReport& r) {
  std::string text;
  for (const LegReport& l : r.legs)
    text += fmt::format(
        "leg {:>2} {:<5} {:<8} {:<13} offset {:>7} planning {:6.2f} ms ({} call{}), {:5.2f} s{}\n",
        l.leg + 1, enumName(l.kind), l.object, l.success ? "succeeded" : l.failure,
        l.offset_m >= 0.0 ? fmt::format("{:.1f} mm", 1e3 * l.offset_m) : std::string("-"),
        l.planning_ms, l.calls, l.calls == 1 ? "" : "s", l.duration_s,
        l.success || l.detail.empty() ? std::string() : ": " + l.detail);
  return text + fmt::format("{}: {} of {} legs succeeded{}; flight {:.2f} s, planning {:.1f} ms",
                            r.name, r.legsSucceeded(), r.legs_total,
                            r.failed_leg >= 0 ? fmt::format(", stopped at leg {}", r.failed_leg + 1)
                                              : std::string(),
                            r.flight_s, r.planning_ms);
}

}  // namespace talon::mission
