#include "talon/traj/samples.h"

#include <algorithm>
#include <cmath>

#include "talon/core/error.h"

namespace talon::traj {

SampledTrajectory SampledTrajectory::fromMinco(const MincoS3& minco, double grasp_time_s,
                                               double rate_hz) {
  TALON_DEMAND(rate_hz > 0.0 && std::isfinite(rate_hz), "sample rate must be positive");
  SampledTrajectory r;
  r.rate_hz = rate_hz;
  r.grasp_time_s = grasp_time_s;
  const double total = minco.totalDuration();
  const int n = static_cast<int>(std::floor(total * rate_hz + 1e-9)) + 1;
  for (auto* v : {&r.p_b, &r.v_b, &r.a_b, &r.j_b, &r.p_D, &r.v_D})
    v->reserve(n);
  for (int k = 0; k < n; ++k) {
    const double t = std::min(k / rate_hz, total);
    const Vec6 p = minco.position(t), v = minco.velocity(t), a = minco.acceleration(t),
               j = minco.jerk(t);
    r.p_b.push_back(p.head<3>());
    r.v_b.push_back(v.head<3>());
    r.a_b.push_back(a.head<3>());
    r.j_b.push_back(j.head<3>());
    r.p_D.push_back(p.tail<3>());
    r.v_D.push_back(v.tail<3>());
  }
  return r;
}

}  // namespace talon::traj
