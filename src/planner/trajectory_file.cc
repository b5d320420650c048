#include "talon/planner/trajectory_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/json_error.h"

namespace talon::planner {

namespace {
using Json = nlohmann::ordered_json;

Json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

Json vec(const VecX& v) {
  Json j = Json::array();
  for (int i = 0; i < v.size(); ++i)
    j.push_back(v[i]);
  return j;
}

Json primitiveJson(const scene::Primitive& p) {
  return {{"name", p.name},
          {"type", enumName(p.shape)},
          {"center_W_m", vec(p.center_W_m)},
          {"half_extents_m", vec(p.half_extents_m)}};
}

Json samplesJson(const opt::ProblemModel& model, const traj::SampledTrajectory& s) {
  Json t = Json::array(), pb = t, vb = t, ab = t, jb = t, ep = t, ev = t;
  for (int k = 0; k < s.size(); ++k) {
    t.push_back(std::min(s.time(k), s.duration()));
    pb.push_back(vec(s.p_b[k]));
    vb.push_back(vec(s.v_b[k]));
    ab.push_back(vec(s.a_b[k]));
    jb.push_back(vec(s.j_b[k]));
    ep.push_back(vec(s.p_D[k]));
    ev.push_back(vec(s.v_D[k]));
  }
  return {{"rate_hz", s.rate_hz},
          {"t", t},
          {"p_b", pb},
          {"v_b", vb},
          {"a_b", ab},
          {"j_b", jb},
          {"ep_D", ep},
          {"ev_D", ev},
          {"p_e_W", pointsJson(model.endEffectorPositions(s))}};
}

// Knots (start, waypoints, end) with the end effector in the world, for plots.
Json knotsJson(const opt::ProblemModel& model, const scene::Condition& c, const VecX& z) {
  traj::MincoS3 minco;
  model.buildTrajectory(c, z, &minco);
  const traj::ZLayout layout = model.layout();
  Json knots = Json::array();
  double t = 0.0;
  for (int k = 0; k <= layout.pieces(); ++k) {
    const Vec6 p = minco.position(t), v = minco.velocity(t), a = minco.acceleration(t),
               j = minco.jerk(t);
    const robot::EndEffectorState ee = model.endEffector().evaluate(
        p.head<3>(), v.head<3>(), a.head<3>(), j.head<3>(), p.tail<3>(), v.tail<3>());
    knots.push_back({{"t", t}, {"p_b", vec(Vec3(p.head<3>()))}, {"p_e_W", vec(ee.p_W)}});
    if (k < layout.pieces()) t += layout.duration(z, k);
  }
  return knots;
}

// The sampled terms' checks (the grasp errors are written apart) and the worst ratio.
Json reportJson(const opt::TrajectoryReport& r) {
  Json j = Json::object();
  for (const opt::CheckResult& c : r.checks)
    if (c.spec.kind != opt::CheckKind::kError) j[c.spec.key] = c.value;
  j["worst_limit_ratio"] = r.worst_limit_ratio;
  return j;
}

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

const nlohmann::json& member(const nlohmann::json& j, const std::string& path, const char* key) {
  if (!j.contains(key)) refuse(path, fmt::format("no \"{}\" (write it with talon plan)", key));
  return j[key];
}

VecX numbers(const nlohmann::json& j, const std::string& path, const char* key, int size) {
  if (!j.is_array() || static_cast<int>(j.size()) != size)
    refuse(path, fmt::format("\"{}\" must be an array of {} numbers", key, size));
  VecX v(size);
  for (int i = 0; i < size; ++i) {
    if (!j[i].is_number()) refuse(path, fmt::format("\"{}\"[{}] is not a number", key, i));
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) refuse(path, fmt::format("\"{}\" has non-finite entries", key));
  return v;
}
}  // namespace

nlohmann::ordered_json sceneJson(const scene::Scene& scene) {
  Json g;
  g["task"] = enumName(scene.task);
  g["ground_z_m"] = scene.ground_z_m;
  g["tables"] = Json::array();
  for (const auto& p : scene.tables)
    g["tables"].push_back(primitiveJson(p));
  g["obstacles"] = Json::array();
  for (const auto& p : scene.obstacles)
    g["obstacles"].push_back(primitiveJson(p));
  if (scene.hasObject()) g["object"] = primitiveJson(scene.objectPrimitive());
  return g;
}

namespace {
// The gate of a condition (task gate): its four bars, for the plotter and the viewer.
// The boxes the condition places (the gate's bars, the basket): scene::Scene::taskBoxes.
Json taskBoxesJson(const scene::Scene& scene, const scene::Condition& c) {
  Json bars = Json::array();
  for (const scene::OrientedBox& b : scene.taskBoxes(c))
    bars.push_back(
        {{"center_W_m", vec(b.center_W_m)},
         {"axes_W", {vec(Vec3(b.R_W.col(0))), vec(Vec3(b.R_W.col(1))), vec(Vec3(b.R_W.col(2)))}},
         {"half_m", vec(b.half_m)}});
  return bars;
}
}  // namespace

nlohmann::ordered_json pointsJson(const std::vector<Vec3>& points) {
  Json a = Json::array();
  for (const Vec3& p : points)
    a.push_back(vec(p));
  return a;
}

nlohmann::ordered_json trajectoryJson(const Pipeline& pipeline, const PlanResult& plan,
                                      double sample_rate_hz) {
  const opt::ProblemModel& model = pipeline.model();
  const opt::OptimizationResult& r = plan.optimization;
  const traj::ZLayout layout = model.layout();
  Json j;
  j["format"] = "talon-trajectory";
  j["version"] = kTrajectoryFileVersion;
  j["condition"] = vec(VecX(plan.condition.vector()));
  if (!model.scene().taskBoxes(plan.condition).empty())
    j["task_boxes"] = taskBoxesJson(model.scene(), plan.condition);
  j["start_W"] = vec(plan.start_W);
  j["end_W"] = vec(plan.end_W);
  j["grasp_point_W"] = vec(model.graspPoint());
  j["z"] = vec(r.z);
  j["pieces"] = layout.pieces();
  j["durations"] = vec(VecX(layout.durations(r.z)));
  j["grasp_waypoint"] = layout.graspWaypoint();
  j["grasp_time"] = r.grasp_time_s;
  j["objective"] = r.objective;
  // The prescribed P/V/O grasp terms or a learned grasp cost (`eq:eac_grasping_cost`; its pass
  // test bounds the generic penalties).
  j["grasp_cost"] = model.graspCost() != nullptr ? "learned" : "prescribed";
  j["penalty_objective"] = r.penalty_objective;
  j["pass_test"] = enumName(model.settings().calibration.test);
  j["tau_J"] = model.settings().calibration.tau_J;
  j["passed"] = r.passed;
  j["usable"] = plan.usable();
  j["usable_failure"] = plan.inspected ? plan.report.failure : "not inspected";
  Json terms;
  for (int t = 0; t < opt::kNumTerms; ++t)
    terms[opt::termName(static_cast<opt::Term>(t))] = r.terms[t];
  j["terms"] = terms;
  j["grasp_errors"] = {{"position_m", r.grasp.position_m},
                       {"velocity_m_s", r.grasp.velocity_m_s},
                       {"thrust_direction_deg", r.grasp.thrust_direction_deg}};
  if (plan.inspected) j["limits"] = reportJson(plan.report);
  j["status"] = opt::statusName(r.status);
  j["message"] = r.message;
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["timings_ms"] = {{"load", plan.timings.load_ms},
                     {"init", plan.timings.init_ms},
                     {"solve", plan.timings.solve_ms},
                     {"inspect", plan.timings.inspect_ms}};
  j["solve_ms"] = plan.timings.solve_ms;
  j["init_ms"] = plan.timings.init_ms;
  j["samples"] = samplesJson(model, model.sampleTrajectory(plan.condition, r.z, sample_rate_hz));
  j["knots"] = knotsJson(model, plan.condition, r.z);
  j["init"] = {{"method", plan.init.method}, {"z0", vec(plan.init.z)}};
  if (!plan.init.path_W.empty()) {
    Json path = Json::array();
    for (const Vec3& p : plan.init.path_W)
      path.push_back(vec(p));
    j["init"]["path_W"] = path;
  }
  j["scene"] = sceneJson(model.scene());
  return j;
}

void writeTrajectoryFile(const std::string& path, const Pipeline& pipeline, const PlanResult& plan,
                         double sample_rate_hz, const nlohmann::ordered_json& extra) {
  nlohmann::ordered_json j = trajectoryJson(pipeline, plan, sample_rate_hz);
  for (const auto& [key, value] : extra.items())
    j[key] = value;
  writeFileAtomic(path, j.dump(1) + "\n");
}

std::string trajectoryChecksum(const scene::Condition& condition, const VecX& z) {
  Checksum sum;
  sum.add("talon-trajectory");
  sum.addRowMajor(condition.vector());
  sum.addRowMajor(z);
  return sum.hex();
}

TrajectoryFile readTrajectoryFile(const std::string& path, const Pipeline& pipeline) {
  nlohmann::json j;
  try {
    j = parseJson(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    refuse(path, "not valid JSON (" + jsonError(e) + ")");
  }
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != "talon-trajectory")
    refuse(path,
           "not a Talon trajectory file (no \"format\": \"talon-trajectory\"; write it "
           "with talon plan)");
  const nlohmann::json& version = member(j, path, "version");
  if (!version.is_number_integer() || version.get<int>() != kTrajectoryFileVersion)
    refuse(path, fmt::format("trajectory file version {} (this build reads version {})",
                             version.dump(), kTrajectoryFileVersion));
  const traj::ZLayout layout = pipeline.layout();
  TrajectoryFile f;
  f.path = path;
  f.condition = scene::Condition::fromVector(
      numbers(member(j, path, "condition"), path, "condition", pipeline.scene().conditionSize()));
  f.z = numbers(member(j, path, "z"), path, "z", layout.size());
  const std::string bad_z = opt::guessProblem(pipeline.optimizer(), f.z);
  if (!bad_z.empty()) refuse(path, "\"z\": " + bad_z);
  const std::string bad_c = pipeline.conditionProblem(f.condition);
  if (!bad_c.empty()) refuse(path, "\"condition\": " + bad_c);
  // The condition is local to the scene's grasp point: a file planned in another scene is
  // another trajectory here (and would be flown or drawn among the wrong obstacles).
  if (member(j, path, "scene") != nlohmann::json::parse(sceneJson(pipeline.scene()).dump()))
    refuse(path, "planned in another scene than " + pipeline.scene().source +
                     " (its \"scene\" differs): give that scene with --scene");

  const nlohmann::json& s = member(j, path, "samples");
  if (!s.is_object()) refuse(path, "\"samples\" must be an object");
  const nlohmann::json& rate = member(s, path, "rate_hz");
  // The simulator's reference-rate range (sim settings reference_rate_hz).
  if (!rate.is_number() || !(rate.get<double>() >= kMinSampleRateHz) ||
      !(rate.get<double>() <= kMaxSampleRateHz))
    refuse(path, fmt::format("samples.rate_hz must be a number in [{}, {}] Hz (got {})",
                             kMinSampleRateHz, kMaxSampleRateHz, rate.dump()));

  f.reference = pipeline.model().sampleTrajectory(f.condition, f.z, rate.get<double>());

  // The stored samples must be the ones z gives (to the printed precision).
  constexpr double kTolerance = 1e-9;
  const nlohmann::json& grasp_time = member(j, path, "grasp_time");
  if (!grasp_time.is_number() ||
      !(std::abs(grasp_time.get<double>() - f.reference.grasp_time_s) <= kTolerance))
    refuse(path, fmt::format("\"grasp_time\" {} is not the grasp time of \"z\" ({:.6f} s): the "
                             "file was edited (replan it with talon plan)",
                             grasp_time.dump(), f.reference.grasp_time_s));
  const VecX durations = numbers(member(j, path, "durations"), path, "durations", layout.pieces());
  if (!((durations - layout.durations(f.z)).cwiseAbs().maxCoeff() <= kTolerance))
    refuse(path, "\"durations\" are not the durations of \"z\": the file was edited");
  const struct {
    const char* key;
    const std::vector<Vec3>* derived;
  } fields[] = {{"p_b", &f.reference.p_b}, {"v_b", &f.reference.v_b},  {"a_b", &f.reference.a_b},
                {"j_b", &f.reference.j_b}, {"ep_D", &f.reference.p_D}, {"ev_D", &f.reference.v_D}};
  for (const auto& field : fields) {
    const nlohmann::json& list = member(s, path, field.key);
    if (!list.is_array() || list.size() != field.derived->size())
      refuse(path,
             fmt::format("samples.{} has {} entries, z gives {}: the samples do not belong "
                         "to this z (edited file?)",
                         field.key, list.is_array() ? list.size() : 0, field.derived->size()));
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Vec3 stored = numbers(list[k], path, field.key, 3);
      if ((stored - (*field.derived)[k]).cwiseAbs().maxCoeff() > kTolerance)
        refuse(path, fmt::format("samples.{}[{}] disagrees with the trajectory of \"z\" by {:.3g}: "
                                 "the file was edited (replan it with talon plan)",
                                 field.key, k, (stored - (*field.derived)[k]).norm()));
    }
  }
  // The rest of what condition + z give is read by plots and scripts: it must be theirs too.
  const nlohmann::json& t = member(s, path, "t");
  if (!t.is_array() || static_cast<int>(t.size()) != f.reference.size())
    refuse(path, fmt::format("samples.t has {} entries, z gives {}: the file was edited",
                             t.is_array() ? t.size() : 0, f.reference.size()));
  const VecX times = numbers(t, path, "samples.t", f.reference.size());
  for (int k = 0; k < f.reference.size(); ++k)
    if (!(std::abs(times[k] - std::min(f.reference.time(k), f.reference.duration())) <= kTolerance))
      refuse(path,
             fmt::format("samples.t[{}] is not the time of sample {}: the file was edited", k, k));
  const auto integer = [&](const char* key, int derived) {
    const nlohmann::json& v = member(j, path, key);
    if (!v.is_number_integer() || v.get<long long>() != derived)
      refuse(path, fmt::format("\"{}\" is not {}, the value of this trajectory: the file was "
                               "edited (replan it with talon plan)",
                               key, derived));
  };
  integer("pieces", layout.pieces());
  integer("grasp_waypoint", layout.graspWaypoint());
  const opt::Endpoints ends = pipeline.model().endpoints(f.condition);
  const std::pair<const char*, Vec3> points[] = {{"start_W", ends.start_W},
                                                 {"end_W", ends.end_W},
                                                 {"grasp_point_W", pipeline.model().graspPoint()}};
  for (const auto& [key, derived] : points)
    if (!((Vec3(numbers(member(j, path, key), path, key, 3)) - derived).cwiseAbs().maxCoeff() <=
          kTolerance))
      refuse(path, fmt::format("\"{}\" is not the point of this condition: the file was edited "
                               "(replan it with talon plan)",
                               key));
  const bool boxes = !pipeline.scene().taskBoxes(f.condition).empty();
  if (boxes != j.contains("task_boxes") ||
      (boxes && j["task_boxes"] !=
                    nlohmann::json::parse(taskBoxesJson(pipeline.scene(), f.condition).dump())))
    refuse(path,
           "\"task_boxes\" are not the gate's bars or the basket of this condition: the file was "
           "edited (replan it with talon plan)");
  return f;
}

}  // namespace talon::planner
