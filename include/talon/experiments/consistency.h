/// @file
/// Trajectory consistency after Online Evolution (paper: Q4, `subsec:trajectory_consistency`),
/// for the heuristic, Offline and Online initializers. Spatial differences are the discrete
/// Frechet distance between world end-effector paths resampled to 65 equal-arc points.
///  (a, b) Sensitivity: from a method's initialization of a condition, each intermediate
///         waypoint coordinate (platform x y z, ^D p_e x y z) is shifted by +-5..20 mm, or all
///         durations scaled by 1 +- 5..20 %, and the optimized path compared with the unperturbed
///         optimum.
///  (c)    Nearby conditions: start and end moved inside a cube around a base condition; the
///         medoid path and the 10th-90th percentile of the displacement normal to it (x-z).
///  (d-f)  Across conditions: each optimized path in a canonical frame (grasp point at the
///         origin, start-to-end heading along +x), split at t_g into pre- and post-grasp parts of
///         unit length; y = [first principal coefficient of the shape, the two lengths, the two
///         durations]. A constant model (the development mean) and a quadratic model (ridge
///         regression on 1, c, c c^T) predict y; reconstruction errors (Frechet) and timing
///         errors on fresh conditions.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "talon/planner/pipeline.h"

namespace talon::experiments {

/// Resamples the polyline @p path to @p n >= 2 points equally spaced in arc length.
std::vector<Vec3> equalArcSamples(const std::vector<Vec3>& path, int n);
/// The discrete Frechet distance between two point sequences.
double discreteFrechet(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

/// What the three studies run.
struct ConsistencyOptions {
  int samples = 65;                ///< equal-arc samples per path
  int sensitivity_conditions = 8;  ///< conditions of study (a), averaged
  std::vector<double> position_deltas_m = {-0.02, -0.01, -0.005, 0.005, 0.01, 0.02};
  std::vector<double> duration_deltas = {-0.2, -0.1, -0.05, 0.05, 0.1, 0.2};
  int nearby_samples = 32;            ///< conditions of study (c)
  double nearby_half_width_m = 0.05;  ///< start and end move in a cube of this half width
  int development = 200;              ///< conditions the models of (d-f) are fitted on
  int evaluation = 48;                ///< fresh conditions they are evaluated on
  double ridge = 1e-2;                ///< L2 weight of the quadratic model (standardized inputs)
  std::uint64_t seed = 1300;          ///< (a) and development: seed; evaluation: seed + 1
  int threads = 1;
};

/// Runs the three studies for the named initializers; @p progress gets (stage text, done,
/// total).
nlohmann::ordered_json runConsistency(
    const planner::Pipeline& pipeline,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& methods,
    const ConsistencyOptions& options,
    const std::function<void(const std::string&, int, int)>& progress = {});

/// The summary tables as Markdown beside the paper's numbers.
std::string consistencyMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
