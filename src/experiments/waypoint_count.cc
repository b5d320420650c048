#include "talon/experiments/waypoint_count.h"

#include <fmt/format.h>

#include "talon/core/error.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

nlohmann::ordered_json runWaypointCount(const planner::Pipeline& pipeline,
                                        const std::vector<scene::Condition>& conditions,
                                        const std::vector<int>& counts,
                                        const std::function<void(int, int)>& progress) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  const int total = static_cast<int>(counts.size() * conditions.size());
  int done = 0;
  for (const int n : counts) {
    if (n < 1 || n % 2 == 0 || n > 31)
      throw InputError(fmt::format("waypoint count {}: use an odd number in [1, 31]", n));
    opt::OptimizerSettings s = pipeline.optimizer();
    s.pieces = n + 1;
    s.grasp_waypoint = (n + 1) / 2;
    s.validate("waypoint-count study");
    const planner::Pipeline p(pipeline.robot(), pipeline.scene(), s, pipeline.heuristicSettings());
    const auto heuristic = p.heuristic();
    opt::Workspace ws = p.makeWorkspace();
    for (std::size_t i = 0; i < conditions.size(); ++i) {
      const planner::PlanResult r = p.plan(conditions[i], *heuristic, ws, nullptr, {false});
      if (progress) progress(++done, total);
      nlohmann::ordered_json row = {{"condition", i},
                                    {"intermediate_waypoints", n},
                                    {"pieces", n + 1},
                                    {"planned", r.planned()}};
      if (r.planned()) {
        const opt::OptimizationResult& o = r.optimization;
        const traj::SampledTrajectory t = p.model().sampleTrajectory(conditions[i], o.z, 50.0);
        row["passed"] = o.passed;
        row["objective"] = o.objective;
        row["penalty_objective"] = o.penalty_objective;
        row["iterations"] = o.iterations;
        row["solve_ms"] = o.solve_ms;
        row["duration_s"] = t.duration();
        row["grasp_position_mm"] = 1e3 * o.grasp.position_m;
        row["platform_W"] = planner::pointsJson(t.p_b);
        row["end_effector_W"] = planner::pointsJson(p.model().endEffectorPositions(t));
      }
      rows.push_back(row);
    }
  }
  nlohmann::ordered_json conds = nlohmann::ordered_json::array();
  for (const scene::Condition& c : conditions) {
    const Vec6 v = c.vector();
    conds.push_back({v[0], v[1], v[2], v[3], v[4], v[5]});
  }
  return {{"conditions", conds},
          {"pass_test", enumName(pipeline.optimizer().calibration.test)},
          {"tau_J", pipeline.optimizer().calibration.tau_J},
          {"grasp_point_W",
           {pipeline.scene().localToWorld(Vec3::Zero()).x(),
            pipeline.scene().localToWorld(Vec3::Zero()).y(),
            pipeline.scene().localToWorld(Vec3::Zero()).z()}},
          {"runs", rows}};
}

std::string waypointCountMarkdown(const nlohmann::ordered_json& j) {
  std::string md = fmt::format(
      "Waypoint count (heuristic initialization; tau_J {} on the {}):\n\n"
      "| condition | intermediate waypoints | J | tested part | passes | iterations | solve [ms] | "
      "duration [s] | grasp position error [mm] |\n|---|---|---|---|---|---|---|---|---|\n",
      j["tau_J"].get<double>(), j["pass_test"].get<std::string>());
  for (const auto& r : j["runs"]) {
    if (!r["planned"].get<bool>()) {
      md += fmt::format("| {} | {} | no initialization | | | | | | |\n", r["condition"].get<int>(),
                        r["intermediate_waypoints"].get<int>());
      continue;
    }
    md += fmt::format("| {} | {} | {:.1f} | {:.2f} | {} | {} | {:.2f} | {:.2f} | {:.2f} |\n",
                      r["condition"].get<int>(), r["intermediate_waypoints"].get<int>(),
                      r["objective"].get<double>(), r["penalty_objective"].get<double>(),
                      r["passed"].get<bool>() ? "yes" : "no", r["iterations"].get<int>(),
                      r["solve_ms"].get<double>(), r["duration_s"].get<double>(),
                      r["grasp_position_mm"].get<double>());
  }
  return md;
}

}  // namespace talon::experiments
