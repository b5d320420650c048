#include "talon/experiments/consistency.h"

#include "talon/core/error.h"
#include "talon/experiments/waypoint_count.h"

#include <gtest/gtest.h>

#include <cmath>

namespace talon::experiments {
namespace {

// Equal-arc resampling of an L-shaped polyline: the points are evenly spaced along it and keep
// its end points.
TEST(Consistency, EqualArcSamplesAreEvenlySpaced) {
  const std::vector<Vec3> path = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0)};
  const std::vector<Vec3> s = equalArcSamples(path, 5);  // length 4: spacing 1
  ASSERT_EQ(s.size(), 5u);
  EXPECT_LT((s[0] - Vec3(0, 0, 0)).norm(), 1e-12);
  EXPECT_LT((s[1] - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((s[2] - Vec3(1, 1, 0)).norm(), 1e-12);
  EXPECT_LT((s[4] - Vec3(1, 3, 0)).norm(), 1e-12);
  const std::vector<Vec3> one = equalArcSamples({Vec3(2, 2, 2)}, 3);
  EXPECT_LT((one[2] - Vec3(2, 2, 2)).norm(), 1e-12);
}

// Discrete Frechet on closed-form cases: a translated copy is at its offset; a path against its
// reverse at the largest end-to-end mismatch; the measure is symmetric and 0 on itself.
TEST(Consistency, DiscreteFrechetMatchesClosedForms) {
  std::vector<Vec3> a, b, r;
  for (int k = 0; k <= 10; ++k) {
    a.emplace_back(0.1 * k, 0.0, 0.0);
    b.emplace_back(0.1 * k, 0.3, 0.4);  // offset 0.5
  }
  r.assign(a.rbegin(), a.rend());
  EXPECT_NEAR(discreteFrechet(a, b), 0.5, 1e-12);
  EXPECT_NEAR(discreteFrechet(b, a), 0.5, 1e-12);
  EXPECT_EQ(discreteFrechet(a, a), 0.0);
  EXPECT_NEAR(discreteFrechet(a, r), 1.0, 1e-12);  // the start must meet the far end
  // A detour of height h in the middle: the distance is h.
  std::vector<Vec3> c = a;
  c[5].y() = 0.25;
  EXPECT_NEAR(discreteFrechet(a, c), 0.25, 1e-12);
}

// The studies on a tiny configuration: every number is finite and in range, and the heuristic's
// sensitivity to a zero perturbation list entry is zero (same start, same optimum).
TEST(Consistency, RunsTheThreeStudies) {
  const planner::Pipeline pipeline = planner::Pipeline::load();
  const auto heuristic = pipeline.heuristic();
  ConsistencyOptions o;
  o.sensitivity_conditions = 1;
  o.position_deltas_m = {0.0, 0.01};
  o.duration_deltas = {0.0};
  o.nearby_samples = 4;
  o.development = 30;
  o.evaluation = 3;
  o.threads = 2;
  const auto j = runConsistency(pipeline, {{"heuristic", heuristic.get()}}, o);
  const auto& r = j["methods"]["heuristic"];
  const auto& grid = r["sensitivity"]["waypoint_grid_m"];
  ASSERT_EQ(grid.size(), 5u);
  for (const auto& w : grid)
    for (const auto& coord : w) {
      EXPECT_EQ(coord[0].get<double>(), 0.0);  // delta 0: the identical optimization
      EXPECT_GE(coord[1].get<double>(), 0.0);
      EXPECT_LT(coord[1].get<double>(), 1.0);
    }
  EXPECT_EQ(r["sensitivity"]["duration_m"][0].get<double>(), 0.0);
  EXPECT_EQ(r["nearby"]["medoid_W"].size(), 65u);
  EXPECT_GE(r["nearby"]["median_band_width_m"].get<double>(), 0.0);
  const auto& a = r["across"];
  ASSERT_TRUE(a.contains("median_frechet_quadratic_m")) << a.dump();
  EXPECT_EQ(a["frechet_constant_m"].size(), 3u);
  EXPECT_GT(a["pc1_explained"].get<double>(), 0.0);
  EXPECT_LE(a["pc1_explained"].get<double>(), 1.0);
  EXPECT_NE(consistencyMarkdown(j).find("| heuristic |"), std::string::npos);
}

// The waypoint-count study plans with M = n + 1 pieces and the grasp at the middle waypoint; the
// end effector reaches the grasp point with each count; even counts are refused.
TEST(WaypointCount, PlansEachCountWithTheGraspInTheMiddle) {
  const planner::Pipeline pipeline = planner::Pipeline::load();
  const std::vector<scene::Condition> c = {pipeline.sampleCondition(1400, 0)};
  const auto j = runWaypointCount(pipeline, c, {3, 7});
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["pieces"].get<int>(), 4);
  EXPECT_EQ(j["runs"][1]["pieces"].get<int>(), 8);
  for (const auto& r : j["runs"]) {
    ASSERT_TRUE(r["planned"].get<bool>());
    EXPECT_LT(r["grasp_position_mm"].get<double>(), 10.0);
    EXPECT_GT(r["end_effector_W"].size(), 10u);
  }
  EXPECT_THROW(runWaypointCount(pipeline, c, {4}), InputError);
}

}  // namespace
}  // namespace talon::experiments
