#include "talon/traj/duration_map.h"

#include <cmath>

namespace talon::traj {

double DurationMap::toDuration(double tau) const {
  if (tau > 0.0) return scale_ * ((0.5 * tau + 1.0) * tau + 1.0);
  return scale_ / ((0.5 * tau - 1.0) * tau + 1.0);
}

double DurationMap::toTau(double duration_s) const {
  const double t = duration_s / scale_;
  if (t > 1.0) return std::sqrt(2.0 * t - 1.0) - 1.0;
  return 1.0 - std::sqrt(2.0 / t - 1.0);
}

double DurationMap::derivative(double tau) const {
  if (tau > 0.0) return scale_ * (tau + 1.0);
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  return scale_ * (1.0 - tau) / (den * den);
}

}  // namespace talon::traj
