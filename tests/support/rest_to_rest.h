/// @file
/// A constructed whole-body reference for simulator tests: rest to rest along a straight line.
#pragma once

#include <cmath>

#include "talon/core/types.h"
#include "talon/traj/samples.h"

namespace talon::test {

/// From @p a to @p b (platform, world) over @p seconds with the cosine profile
/// s(t) = (1 - cos(pi t / seconds)) / 2 (peak speed pi |b - a| / (2 seconds) at the middle),
/// sampled at @p rate_hz, the end effector held at @p p_D in F_D, key time @p key_time_s.
inline traj::SampledTrajectory restToRest(const Vec3& a, const Vec3& b, double seconds,
                                          double rate_hz, const Vec3& p_D, double key_time_s) {
  traj::SampledTrajectory r;
  r.rate_hz = rate_hz;
  const int n = static_cast<int>(seconds * r.rate_hz);
  const double w = M_PI / seconds;
  const Vec3 d = b - a;
  for (int k = 0; k <= n; ++k) {
    const double t = k / r.rate_hz;
    r.p_b.push_back(a + (0.5 - 0.5 * std::cos(w * t)) * d);
    r.v_b.push_back(0.5 * w * std::sin(w * t) * d);
    r.a_b.push_back(0.5 * w * w * std::cos(w * t) * d);
    r.j_b.push_back(-0.5 * w * w * w * std::sin(w * t) * d);
    r.p_D.push_back(p_D);
    r.v_D.push_back(Vec3::Zero());
  }
  r.grasp_time_s = key_time_s;
  return r;
}

}  // namespace talon::test
