/// @file
/// Datasets of optimized trajectories in HDF5 (readable from Python with h5py): `c` (N x 6),
/// `z0` (N x |z|, the initialization), `u_star` (N x |z|, the optimized trajectory), `J` (N),
/// `iterations` (N), and string attributes (seed, command, tau_J, ...).
#pragma once

#include <map>
#include <string>

#include "talon/core/types.h"

namespace talon::learn {

/// An offline (or replay) dataset.
struct TrajectoryDataset {
  MatX c;          ///< conditions (N x |c|: start, end, the task's entries), local frame [m]
  MatX z0;         ///< initializations (N x |z|)
  MatX u_star;     ///< optimized trajectories (N x |z|)
  VecX objective;  ///< J of each (N)
  Eigen::VectorXi iterations;                     ///< optimizer iterations (N)
  std::map<std::string, std::string> attributes;  ///< provenance

  /// An empty dataset whose z columns have @p z_size entries and whose conditions
  /// @p condition_size (6 for the grasp; scene::Scene::conditionSize).
  static TrajectoryDataset empty(int z_size, int condition_size = 6);
  /// Number of rows.
  int size() const { return static_cast<int>(c.rows()); }
  /// Appends one row.
  void append(const VecX& condition, const VecX& initialization, const VecX& optimized, double j,
              int iteration_count);
  /// Drops the @p n oldest rows.
  void dropOldest(int n);
  /// Writes @p path (to a temporary file, then renamed). Throws InputError.
  void save(const std::string& path) const;
  /// Reads @p path; throws InputError naming the file and what is missing or inconsistent: a
  /// checksum that does not match the content, non-finite rows, unequal lengths.
  static TrajectoryDataset load(const std::string& path);
  /// What makes the rows unusable for training ("" when nothing): non-finite values.
  std::string problem() const;
  /// Checksum of every array and attribute (the "checksum" attribute, checked on load).
  std::string checksum() const;
  /// FNV-1a 64-bit hash (hex) of c and u_star: the data hash recorded in models.
  std::string hash() const;
};

}  // namespace talon::learn
