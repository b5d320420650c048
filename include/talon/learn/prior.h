/// @file
/// The trajectory prior f_theta (`eq:trajectory_prior_mapping`): an MLP from the standardized
/// condition c to the normalized initialization u_hat, and N_z^{-1} back to z. Stored as a
/// safetensors file with metadata (architecture, normalization, data hash, seed, project
/// version); a file that does not match is refused with a clear error.
#pragma once

#include <map>
#include <string>

#include "talon/learn/mlp.h"
#include "talon/learn/normalization.h"

namespace talon::learn {

/// The prior network with its normalization.
class TrajectoryPrior {
 public:
  TrajectoryPrior() = default;
  TrajectoryPrior(Mlp mlp, Normalization normalization,
                  std::map<std::string, std::string> metadata = {});

  /// u_hat = f(N_c(c)) (normalized space).
  VecX predictNormalized(const VecX& c) const;
  /// z = N_z^{-1}(f(N_c(c))) (waypoints [m], durations [s]).
  VecX predict(const VecX& c) const;

  /// Saves to safetensors (metadata includes architecture and kind).
  void save(const std::string& path) const;
  /// Loads and checks a prior file; throws InputError naming the file and the problem.
  static TrajectoryPrior load(const std::string& path);

  const Mlp& mlp() const { return mlp_; }
  const Normalization& normalization() const { return normalization_; }
  /// Metadata strings (data_hash, seed, command, ...).
  std::map<std::string, std::string>& metadata() { return metadata_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

 private:
  Mlp mlp_;
  Normalization normalization_;
  std::map<std::string, std::string> metadata_;
};

/// Path of the shipped Online (evolved) prior, models/prior-online.safetensors.
std::string defaultOnlinePriorPath();
/// Path of the shipped Offline prior, models/prior-offline.safetensors.
std::string defaultOfflinePriorPath();

}  // namespace talon::learn
