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
  for (int k = 0; k < n; ++k)
    r.append(minco, std::min(k / rate_hz, total));
  return r;
}

void SampledTrajectory::append(const MincoS3& minco, double t) {
  const Vec6 p = minco.position(t), v = minco.velocity(t), a = minco.acceleration(t),
             j = minco.jerk(t);
  p_b.push_back(p.head<3>());
  v_b.push_back(v.head<3>());
  a_b.push_back(a.head<3>());
  j_b.push_back(j.head<3>());
  p_D.push_back(p.tail<3>());
  v_D.push_back(v.tail<3>());
}

SampledTrajectory SampledTrajectory::spliced(const SampledTrajectory& before, int k_switch,
                                             const MincoS3& after, double after_grasp_time_s) {
  TALON_DEMAND(k_switch > 0 && k_switch < before.size(), "splice index out of range");
  SampledTrajectory r;
  r.rate_hz = before.rate_hz;
  r.grasp_time_s = k_switch / before.rate_hz + after_grasp_time_s;
  const auto head = [&](const std::vector<Vec3>& from, std::vector<Vec3>* to) {
    to->assign(from.begin(), from.begin() + k_switch);
  };
  head(before.p_b, &r.p_b);
  head(before.v_b, &r.v_b);
  head(before.a_b, &r.a_b);
  head(before.j_b, &r.j_b);
  head(before.p_D, &r.p_D);
  head(before.v_D, &r.v_D);
  const double total = after.totalDuration();
  const int n = static_cast<int>(std::floor(total * r.rate_hz + 1e-9)) + 1;
  for (int k = 0; k < n; ++k)
    r.append(after, std::min(k / r.rate_hz, total));
  return r;
}

}  // namespace talon::traj
