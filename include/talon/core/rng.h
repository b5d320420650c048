/// @file
/// A seeded random number generator. Every random draw in Talon goes through one of these, so
/// that a run is a pure function of its seeds.
#pragma once

#include <cstdint>
#include <random>

#include "talon/core/types.h"

namespace talon {

/// Seeded pseudo-random generator (64-bit Mersenne Twister). Distributions are implemented
/// here rather than with std::*_distribution so that streams are identical across standard
/// libraries.
class Rng {
 public:
  /// Creates a generator from a seed.
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// A generator for stream @p index derived from @p seed (e.g. one per condition or per MPI
  /// rank); streams for different indices are decorrelated by a SplitMix64 mix.
  static Rng forStream(std::uint64_t seed, std::uint64_t index);

  /// Uniform in [0, 1).
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box–Muller, one value per call; the pair's second value is cached).
  double normal();
  /// Normal with mean @p mean and standard deviation @p stddev.
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  /// Integer uniform in [0, n), n > 0.
  std::uint64_t index(std::uint64_t n);
  /// Vector of independent uniforms in [lo_i, hi_i).
  VecX uniform(const VecX& lo, const VecX& hi);
  /// Vector of independent standard normals of size @p n.
  VecX normalVector(int n);

  /// The raw engine, for algorithms that need one.
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  bool has_cached_normal_ = false;
  double cached_normal_ = 0.0;
};

}  // namespace talon
