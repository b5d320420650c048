/// @file
/// The "constraint shaping" study (paper section "Nonconvexity and Local Minima under
/// Progressive Grasp Requirements", Figure constraint_shaping): for one fixed condition, many
/// random initializations are optimized under each progressive objective J^(0)..J^(3), and the
/// final objectives and the distinct local solutions they reach are recorded.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include <string>

#include "talon/core/rng.h"
#include "talon/opt/problem.h"
#include "talon/planner/pipeline.h"

namespace talon::experiments {

/// Settings of the study.
struct LandscapeSettings {
  int initializations = 500;         ///< random initializations per objective, >= 1
  std::uint64_t seed = 1;            ///< seed of the random initializations
  double cluster_radius_m = 0.05;    ///< RMS path distance below which two solutions are one [m]
  double near_best_fraction = 0.02;  ///< "near the best": J <= (1 + this) J_best

  /// The bounds of the settings: each initialization runs four optimizations (one per level),
  /// so 10,000 of them are already hours of work; a merge radius in (0, 10] m.
  static constexpr int kMaxInitializations = 10000;
  static constexpr double kMaxClusterRadiusM = 10.0;
  /// Throws InputError (naming the CLI option) unless 1 <= initializations <=
  /// kMaxInitializations, 0 < cluster_radius_m <= kMaxClusterRadiusM and near_best_fraction is
  /// in [0, 1].
  void validate() const;
};

/// One optimized random initialization.
struct LandscapeRun {
  VecX z0;                 ///< the random initialization
  VecX z;                  ///< the local solution
  VecX signature;          ///< the whole-body path at 21 normalized times (21 x 6, stacked)
  double objective = 0.0;  ///< J^(level)(z)
  int iterations = 0;      ///< L-BFGS iterations
  int cluster = -1;        ///< index of its local solution
  bool usable = false;     ///< passes the 1 ms usable check (grasp criteria included)
};

/// A distinct local solution (a cluster of runs).
struct LocalSolution {
  int representative = 0;  ///< index of the run with the lowest objective in the cluster
  int count = 0;           ///< runs that reached it
  double objective = 0.0;  ///< its (lowest) objective
};

/// The study's outcome for one objective level.
struct LandscapeLevel {
  opt::ObjectiveLevel level = opt::ObjectiveLevel::kJ0;  ///< which J^(k)
  std::vector<LandscapeRun> runs;                        ///< every initialization
  std::vector<LocalSolution> solutions;                  ///< distinct local solutions, best first
  double best_objective = 0.0;                           ///< lowest J over the runs
  int near_best = 0;  ///< runs with J <= (1 + near_best_fraction) J_best
  int usable = 0;     ///< runs passing the usable check
};

/// A random initialization of @p layout between @p ends: platform waypoints uniform in the box
/// spanned by start, end and the grasp point @p grasp_point_W (padded), arm waypoints uniform in
/// a box around the arm's workspace, durations uniform in [0.3, 1.5] s.
VecX randomInitialization(const traj::ZLayout& layout, const opt::Endpoints& ends,
                          const Vec3& grasp_point_W, Rng& rng);

/// The path of a built trajectory at 21 equally spaced normalized times t / T (6-D positions,
/// stacked): two solutions that differ only in how the same path is split into pieces have one
/// signature.
VecX pathSignature(const traj::MincoS3& minco);

/// Groups solutions whose RMS signature distance is below @p radius_m (greedy, best first).
std::vector<LocalSolution> clusterSolutions(std::vector<LandscapeRun>* runs, double radius_m);

/// Runs the study for @p condition under J^(0)..J^(3) of @p pipeline's settings; @p progress
/// (may be empty) is called with (done, total).
std::array<LandscapeLevel, 4> runLandscape(const planner::Pipeline& pipeline,
                                           const scene::Condition& condition,
                                           const LandscapeSettings& landscape,
                                           const std::function<void(int, int)>& progress = {});

/// The study as JSON (with the paths of the six best solutions of each level, for the figure).
nlohmann::ordered_json landscapeJson(const planner::Pipeline& pipeline,
                                     const scene::Condition& condition,
                                     const LandscapeSettings& settings,
                                     const std::array<LandscapeLevel, 4>& levels);
/// The study as a Markdown table.
std::string landscapeMarkdown(const scene::Condition& condition, const LandscapeSettings& settings,
                              const std::array<LandscapeLevel, 4>& levels);

}  // namespace talon::experiments
