/// @file
/// A whole-body trajectory sampled at a fixed rate: what the simulator tracks and what the
/// trajectory file stores beside z (`samples`). Derived from the MINCO trajectory, never
/// edited on its own.
#pragma once

#include <algorithm>
#include <vector>

#include "talon/core/types.h"
#include "talon/traj/minco.h"

namespace talon::traj {

/// Samples k = 0 .. floor(T rate) at t_k = min(k / rate, T).
struct SampledTrajectory {
  double rate_hz = 100.0;                ///< sample rate [Hz]
  double grasp_time_s = 0.0;             ///< t_g [s] (trajectory time)
  std::vector<Vec3> p_b, v_b, a_b, j_b;  ///< platform position, velocity, acceleration, jerk
  std::vector<Vec3> p_D, v_D;            ///< end-effector position and velocity in F_D

  /// Number of samples.
  int size() const { return static_cast<int>(p_b.size()); }
  /// Time of sample k [s].
  double time(int k) const { return k / rate_hz; }
  /// Duration [s].
  double duration() const { return p_b.empty() ? 0.0 : (p_b.size() - 1) / rate_hz; }
  /// One of the sampled series (p_b, v_b, ..., p_D) at time @p t: the neighbouring samples
  /// linearly interpolated, held before the start and after the end. The reference the
  /// simulator tracks, and what its rollout logs are checked against. @p series has size()
  /// entries, at least 2.
  Vec3 at(const std::vector<Vec3>& series, double t) const {
    const double u = std::clamp(t, 0.0, duration()) * rate_hz;
    const std::size_t k0 = std::min(static_cast<std::size_t>(u), series.size() - 2);
    const double w = std::clamp(u - static_cast<double>(k0), 0.0, 1.0);
    return (1 - w) * series[k0] + w * series[k0 + 1];
  }
  /// Samples @p minco at @p rate_hz (> 0).
  static SampledTrajectory fromMinco(const MincoS3& minco, double grasp_time_s,
                                     double rate_hz = 100.0);
  /// A replan switched in at sample @p k_switch (0 < k_switch < before.size(), time
  /// k_switch / rate): @p before's samples 0 .. k_switch - 1, then @p after's (its time 0 at the
  /// switch) at the same rate; its grasp time is the switch time plus @p after_grasp_time_s.
  static SampledTrajectory spliced(const SampledTrajectory& before, int k_switch,
                                   const MincoS3& after, double after_grasp_time_s);

 private:
  /// Appends @p minco's state at time @p t.
  void append(const MincoS3& minco, double t);
};

}  // namespace talon::traj
