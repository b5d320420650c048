/// @file
/// The critic's training data (`eq:eac_labels`): labelled candidates, one row each, as collected
/// by `talon dataset critic` (experiments/critic_labels.h) and read by `talon train critic`.
/// Every column is a double matrix (N x width) as in the HDF5 file (integers and flags stored as
/// exact doubles, as h5py users expect); the file is sealed and checksummed.
#pragma once

#include <map>
#include <string>

#include "talon/core/types.h"

namespace talon::critic {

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

/// Labelled candidates, one row each.
struct LabelDataset {
  MatX scene;       ///< scene index (condition index of the seed)
  MatX source;      ///< CandidateSource
  MatX variant;     ///< perturbation number / scale index (0 otherwise)
  MatX c;           ///< condition (N x |c|: start, end and the task's entries)
  MatX z0;          ///< initialization (N x |z|; zeros when there was none)
  MatX z_star;      ///< optimized (N x |z|; zeros when not planned)
  MatX features;    ///< Psi(c, z*) (N x 90; zeros when not planned)
  MatX objective;   ///< J (file name "J")
  MatX iterations;  ///< optimizer iterations
  MatX planned;     ///< 1 when optimized (0: no guess, or one the optimizer refused)
  MatX passed;      ///< J <= tau_J
  MatX usable;      ///< the 1 ms inspection found it usable
  MatX labels;      ///< the task's events (N x 3, 0/1; scene::taskEventNames)
  MatX failure;     ///< sim::Failure, kNotFlownCode = not flown (attribute failure_names)
  MatX draw;        ///< randomization: mass, friction, offset x, offset y, yaw, width
  MatX sim_seed;    ///< simulator seed as [high 32 bits, low 32 bits]
  std::map<std::string, std::string> attributes;  ///< provenance

  /// An empty dataset for |z| = @p z_size, @p feature_size features and conditions of
  /// @p condition_size entries (scene::Scene::conditionSize).
  static LabelDataset empty(int z_size, int feature_size, int condition_size = 6);
  /// @p rows rows of zeros of those widths.
  static LabelDataset zeros(int rows, int z_size, int feature_size, int condition_size = 6);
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

/// The failure code of a candidate never flown (no trajectory, or one the simulator refuses).
inline constexpr int kNotFlownCode = -1;
/// The failure codes of flown candidates are sim::Failure's, 0 and up, named in the file's
/// attribute "failure_names" ("-1=not_flown,0=none,1=no_contact,..."); a file is read only with
/// codes it names.
/// The candidate sources 0 .. kCandidateSources - 1.
inline constexpr int kCandidateSources = 5;

}  // namespace talon::critic
