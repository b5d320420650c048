/// @file
/// The normalization N_z of the trajectory prior (`eq:trajectory_normalization`): each of the
/// 30 waypoint coordinates standardized by its training mean and standard deviation, each of
/// the 6 durations through its logarithm. The condition c is standardized the same way (the
/// network's input).
#pragma once

#include <string>

#include "talon/core/types.h"

namespace talon::learn {

/// What a trained normalization holds; the prior's loader and trainer refuse anything else.
/// Conditions and waypoints are metres and m/s, durations enter through their logarithm, so a
/// mean beyond 1 km or a spread beyond 1e3 is no trajectory data; fit() floors spreads at 1e-6.
inline constexpr double kNormMaxMean = 1e3, kNormMinSpread = 1e-6, kNormMaxSpread = 1e3;

/// Per-coordinate standardization of the condition (input) and the trajectory (output).
struct Normalization {
  VecX c_mean, c_std;         ///< condition, 6 entries each [m]
  VecX u_mean, u_std;         ///< z with log durations, 36 entries each
  int waypoint_entries = 30;  ///< how many leading entries of z are waypoint coordinates

  /// Fits to rows of @p conditions (N x 6) and @p z (N x 36, durations in seconds); a standard
  /// deviation below 1e-6 is floored there.
  static Normalization fit(const MatX& conditions, const MatX& z, int waypoint_entries = 30);
  /// N_z: z (physical) -> u_hat.
  VecX normalizeZ(const VecX& z) const;
  /// N_z^{-1}: u_hat -> z (physical, durations positive).
  VecX denormalizeZ(const VecX& u_hat) const;
  /// Standardized condition.
  VecX normalizeC(const VecX& c) const;
  /// d z / d u_hat (diagonal) at @p u_hat.
  VecX denormalizeJacobian(const VecX& u_hat) const;
  /// Throws InputError naming @p what when a mean or a spread is not finite or outside the
  /// ranges above (kNormMaxMean, kNormMinSpread, kNormMaxSpread).
  void validate(const std::string& what) const;
};

}  // namespace talon::learn
