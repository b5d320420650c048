#include "trajectory_json.h"

#include <cmath>

#include "cli_util.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::cli {

namespace {
nlohmann::ordered_json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::ordered_json primitiveJson(const scene::Primitive& p) {
  return {{"name", p.name},
          {"type", scene::shapeName(p.shape)},
          {"center_W_m", vec(p.center_W_m)},
          {"half_extents_m", vec(p.half_extents_m)}};
}
}  // namespace

nlohmann::ordered_json trajectoryJson(const opt::WholeBodyProblem& problem,
                                      const opt::OptimizationResult& result,
                                      const opt::TrajectoryReport& report, double init_ms,
                                      const init::HeuristicResult* heuristic,
                                      double sample_rate_hz) {
  const scene::Scene& scene = problem.scene();
  const int m = problem.settings().pieces;
  nlohmann::ordered_json j;
  j["format"] = "talon-trajectory-1";
  j["condition"] = toJson(
      scene::Condition{scene.worldToLocal(problem.start()), scene.worldToLocal(problem.end())}
          .vector());
  j["start_W"] = vec(problem.start());
  j["end_W"] = vec(problem.end());
  j["grasp_point_W"] = vec(problem.graspPoint());
  j["z"] = toJson(result.z);
  j["durations"] = toJson(result.z.tail(m));
  j["grasp_waypoint"] = problem.settings().grasp_waypoint;
  j["grasp_time"] = result.grasp_time_s;
  j["objective"] = result.objective;
  j["tau_J"] = problem.settings().tau_J;
  j["passed"] = result.passed;
  j["usable"] = report.usable;
  j["usable_failure"] = report.failure;
  nlohmann::ordered_json terms;
  for (int t = 0; t < opt::kNumTerms; ++t)
    terms[opt::termName(static_cast<opt::Term>(t))] = result.terms[t];
  j["terms"] = terms;
  j["grasp_errors"] = {{"position_m", result.grasp.position_m},
                       {"velocity_m_s", result.grasp.velocity_m_s},
                       {"thrust_direction_deg", result.grasp.thrust_direction_deg}};
  j["limits"] = {{"speed_ratio", report.speed_ratio},
                 {"thrust_max_ratio", report.thrust_max_ratio},
                 {"thrust_min_ratio", report.thrust_min_ratio},
                 {"tilt_ratio", report.tilt_ratio},
                 {"body_rate_ratio", report.body_rate_ratio},
                 {"servo_rate_ratio", report.servo_rate_ratio},
                 {"joint_limit_excess", report.joint_limit_excess},
                 {"platform_clearance_m", report.platform_clearance_m},
                 {"arm_clearance_m", report.arm_clearance_m},
                 {"ee_table_clearance_m", report.ee_table_clearance_m},
                 {"ee_object_clearance_m", report.ee_object_clearance_m}};
  j["worst_limit_ratio"] = result.worst_limit_ratio;
  j["min_clearance_m"] = result.min_clearance_m;
  j["status"] = opt::statusName(result.status);
  j["message"] = result.message;
  j["iterations"] = result.iterations;
  j["evaluations"] = result.evaluations;
  j["solve_ms"] = result.solve_ms;
  j["init_ms"] = init_ms;

  // 100 Hz samples.
  traj::MincoS3 minco;
  problem.buildTrajectory(result.z, &minco);
  const double total = minco.totalDuration();
  const int n = static_cast<int>(std::floor(total * sample_rate_hz + 1e-9)) + 1;
  nlohmann::ordered_json t = nlohmann::ordered_json::array(), pb = t, vb = t, ab = t, jb = t,
                         ep = t, ev = t, pe = t;
  for (int k = 0; k < n; ++k) {
    const double tk = std::min(k / sample_rate_hz, total);
    const Vec6 p = minco.position(tk), v = minco.velocity(tk), a = minco.acceleration(tk),
               jj = minco.jerk(tk);
    const robot::EndEffectorState ee = problem.endEffector().evaluate(
        p.head<3>(), v.head<3>(), a.head<3>(), jj.head<3>(), p.tail<3>(), v.tail<3>());
    t.push_back(tk);
    pb.push_back(vec(p.head<3>()));
    vb.push_back(vec(v.head<3>()));
    ab.push_back(vec(a.head<3>()));
    jb.push_back(vec(jj.head<3>()));
    ep.push_back(vec(p.tail<3>()));
    ev.push_back(vec(v.tail<3>()));
    pe.push_back(vec(ee.p_W));
  }
  j["samples"] = {{"rate_hz", sample_rate_hz},
                  {"t", t},
                  {"p_b", pb},
                  {"v_b", vb},
                  {"a_b", ab},
                  {"j_b", jb},
                  {"ep_D", ep},
                  {"ev_D", ev},
                  {"p_e_W", pe}};

  // Knots (start, waypoints, end) with the end effector in the world, for plots.
  nlohmann::ordered_json knots = nlohmann::ordered_json::array();
  double tk = 0.0;
  for (int k = 0; k <= m; ++k) {
    const Vec6 p = minco.position(tk), v = minco.velocity(tk), a = minco.acceleration(tk),
               jj = minco.jerk(tk);
    const robot::EndEffectorState ee = problem.endEffector().evaluate(
        p.head<3>(), v.head<3>(), a.head<3>(), jj.head<3>(), p.tail<3>(), v.tail<3>());
    knots.push_back({{"t", tk}, {"p_b", vec(p.head<3>())}, {"p_e_W", vec(ee.p_W)}});
    if (k < m) tk += result.z[6 * (m - 1) + k];
  }
  j["knots"] = knots;
  if (heuristic != nullptr) {
    nlohmann::ordered_json path = nlohmann::ordered_json::array();
    for (const Vec3& p : heuristic->path_W)
      path.push_back(vec(p));
    j["init"] = {{"method", "heuristic"}, {"path_W", path}, {"z0", toJson(heuristic->z)}};
  }
  nlohmann::ordered_json geometry;
  geometry["ground_z_m"] = scene.ground_z_m;
  geometry["tables"] = nlohmann::ordered_json::array();
  for (const auto& p : scene.tables)
    geometry["tables"].push_back(primitiveJson(p));
  geometry["obstacles"] = nlohmann::ordered_json::array();
  for (const auto& p : scene.obstacles)
    geometry["obstacles"].push_back(primitiveJson(p));
  geometry["object"] = primitiveJson(scene.objectPrimitive());
  j["scene"] = geometry;
  return j;
}

VecX readZ(const std::string& path, int expected_size) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.contains("z") || !j["z"].is_array())
    throw InputError(path +
                     ": no \"z\" array (an initialization must hold z, as talon plan writes it)");
  if (static_cast<int>(j["z"].size()) != expected_size)
    throw InputError(path + ": \"z\" has " + std::to_string(j["z"].size()) + " entries, expected " +
                     std::to_string(expected_size));
  VecX z(expected_size);
  for (int i = 0; i < expected_size; ++i) {
    if (!j["z"][i].is_number())
      throw InputError(path + ": \"z\"[" + std::to_string(i) + "] is not a number");
    z[i] = j["z"][i].get<double>();
  }
  if (!z.allFinite()) throw InputError(path + ": \"z\" has non-finite entries");
  return z;
}

}  // namespace talon::cli
