/// @file
/// The trajectory file (JSON, `"format": "talon-trajectory"`, `"version": 2`): written by
/// `talon plan`, read by `talon simulate`, `plan --init FILE`, the plotter and the viewer.
/// The condition and z are the source of truth; the samples (100 Hz), the knots and the scene
/// geometry are derived from them for other programs. Reading re-derives the samples from z
/// and refuses a file whose samples disagree (an edited z or edited samples).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "talon/planner/pipeline.h"
#include "talon/traj/samples.h"

namespace talon::planner {

/// The sample rates a trajectory file may hold [Hz] (the simulator's reference-rate range).
inline constexpr double kMinSampleRateHz = 1.0;
inline constexpr double kMaxSampleRateHz = 1000.0;

/// The schema version this build writes and reads.
constexpr int kTrajectoryFileVersion = 2;

/// The scene geometry of a trajectory file (`"scene"`): ground, tables, obstacles, object.
nlohmann::ordered_json sceneJson(const scene::Scene& scene);
/// A JSON array of [x, y, z] points.
nlohmann::ordered_json pointsJson(const std::vector<Vec3>& points);

/// The JSON document of a plan made by @p pipeline.
nlohmann::ordered_json trajectoryJson(const Pipeline& pipeline, const PlanResult& plan,
                                      double sample_rate_hz = 100.0);

/// Writes the file of a plan made by @p pipeline (atomically); the entries of @p extra (an
/// object, e.g. the deployed planner's report under "deployment") are added to the document.
void writeTrajectoryFile(const std::string& path, const Pipeline& pipeline, const PlanResult& plan,
                         double sample_rate_hz = 100.0,
                         const nlohmann::ordered_json& extra = nlohmann::ordered_json::object());

/// What a trajectory file holds that matters: the condition and z, and the samples derived
/// from them (checked on reading).
struct TrajectoryFile {
  std::string path;                   ///< where it was read from
  scene::Condition condition;         ///< local condition
  VecX z;                             ///< the trajectory
  traj::SampledTrajectory reference;  ///< samples re-derived from z
};

/// What identifies a trajectory: a checksum ("fnv1a64:...") of its condition and z, the source
/// of truth of its file. Outcome files record it (sim::outcomeJson), and `talon view` shows an
/// outcome only beside the trajectory it was flown from.
std::string trajectoryChecksum(const scene::Condition& condition, const VecX& z);

/// Reads @p path for @p pipeline: checks format, version, sizes and finiteness, that it was
/// planned in the pipeline's scene (its "scene" geometry is the pipeline's), rebuilds the
/// trajectory from condition + z and compares it with the stored samples and with every other
/// field they give (durations, grasp time, samples.t, pieces, grasp_waypoint, start_W, end_W,
/// grasp_point_W); an object with a key twice is refused. Throws InputError naming the file and
/// the problem.
TrajectoryFile readTrajectoryFile(const std::string& path, const Pipeline& pipeline);

}  // namespace talon::planner
