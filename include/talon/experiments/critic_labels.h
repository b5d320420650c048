/// @file
/// Label collection for the Execution-Aware Critic (`subsec:execution_aware_critic`): for each
/// scene (condition i of the seed, simulator randomization seed (seed << 32) | i) a pool of
/// candidates -- the heuristic, the Offline and Online predictions, the deployed planner's fixed
/// perturbations of the Online prediction and Gaussian perturbations of it at several scales --
/// each optimized by the deployed optimizer, featurized (Psi) and flown in the simulator.
///
/// The work is split into chunks of scenes; each chunk is one sealed HDF5 file in a parts
/// folder, written atomically and stamped with a fingerprint of every input, so a killed run
/// resumes where it stopped (finished chunks are kept, none is written twice) and MPI ranks
/// (chunk k belongs to rank k % size) fill the same folder; merge() joins the chunks in order,
/// so the dataset does not depend on the number of threads or processes.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/critic/settings.h"
#include "talon/deploy/deployed_planner.h"
#include "talon/planner/pipeline.h"
#include "talon/sim/simulator.h"

namespace talon::experiments {

/// Where a candidate's initialization came from.
enum class CandidateSource {
  kHeuristic = 0,
  kOffline = 1,
  kOnline = 2,
  kDeployPerturbation = 3,
  kGaussian = 4
};
/// "heuristic", "offline", "online", "deploy_perturbation", "gaussian".
const char* candidateSourceName(CandidateSource s);

/// Labelled candidates, one row each; every column is a double matrix (N x width) as in the
/// HDF5 file (integers and flags stored as exact doubles, as h5py users expect).
struct LabelDataset {
  MatX scene;       ///< scene index (condition index of the seed)
  MatX source;      ///< CandidateSource
  MatX variant;     ///< perturbation number / scale index (0 otherwise)
  MatX c;           ///< condition (N x 6)
  MatX z0;          ///< initialization (N x |z|; zeros when there was none)
  MatX z_star;      ///< optimized (N x |z|; zeros when not planned)
  MatX features;    ///< Psi(c, z*) (N x 90; zeros when not planned)
  MatX objective;   ///< J (file name "J")
  MatX iterations;  ///< optimizer iterations
  MatX planned;     ///< 1 when optimized (0: no guess, or one the optimizer refused)
  MatX passed;      ///< J <= tau_J
  MatX usable;      ///< the 1 ms inspection found it usable
  MatX labels;      ///< contact, lift, complete (N x 3, 0/1)
  MatX failure;     ///< sim::Failure, -1 = not flown
  MatX draw;        ///< randomization: mass, friction, offset x, offset y, yaw, width
  MatX sim_seed;    ///< simulator seed as [high 32 bits, low 32 bits]
  std::map<std::string, std::string> attributes;  ///< provenance

  /// An empty dataset for |z| = @p z_size and @p feature_size features.
  static LabelDataset empty(int z_size, int feature_size);
  int size() const { return static_cast<int>(scene.rows()); }
  /// Appends the rows of @p other (same widths).
  void append(const LabelDataset& other);
  /// Writes @p path atomically (sealed HDF5, "talon-labels"); InputError if it cannot.
  void save(const std::string& path) const;
  /// Reads and checks @p path (seal, shapes, checksum, label values); InputError naming it.
  static LabelDataset load(const std::string& path);
  /// Checksum of every column and attribute but "checksum".
  std::string checksum() const;
  /// Hash of the rows (the data hash recorded in critic models).
  std::string hash() const;
  /// The deployed planner's call of each row: 0 for the Online prediction, k for the fixed
  /// perturbation delta_k, -1 for the other candidates.
  VecX deployCalls() const;
};

/// The scale presets of `talon dataset critic --scale`.
struct LabelScale {
  std::string name;  ///< "small" or "paper"
  int scenes = 0;    ///< scenes
};
/// "small" (<= 1 h on a 2-core machine) or "paper" (the paper's ~227,600 labels); InputError
/// for another name.
LabelScale labelScale(const std::string& name);

/// Inputs of a label collection.
struct LabelJob {
  int scenes = 0;                   ///< scenes 0 .. scenes - 1
  std::uint64_t seed = 0;           ///< condition seed (and simulator seeds)
  std::string offline_prior;        ///< Offline model path
  std::string online_prior;         ///< Online model path
  critic::CriticSettings settings;  ///< candidate pool, deploy perturbations, feature times
  std::string parts;                ///< folder of the chunk files
  int threads = 1;
  int rank = 0, ranks = 1;  ///< MPI partition of the chunks
};

/// Candidates per scene of @p settings (1 + 2 + (max_calls - 1) + scales x per_scale).
int candidatesPerScene(const critic::CriticSettings& settings);

/// Collects this rank's missing chunks into job.parts (finished ones are checked and kept).
/// @p progress (may be empty) gets (scenes done by this rank, this rank's scenes).
/// Returns the number of chunks computed now.
int collectLabels(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                  const LabelJob& job, const std::function<void(int, int)>& progress = {});

/// Joins every chunk of @p job in order into one dataset; InputError if one is missing, corrupt
/// or made from other inputs.
LabelDataset mergeLabels(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                         const LabelJob& job);

}  // namespace talon::experiments
