/// @file
/// A smooth positive map from an unconstrained variable tau to a duration T > 0, so that the
/// optimizer can work on tau without bounds:
/// \f[ T(\tau) = \tfrac12\tau^2 + \tau + 1 \;(\tau > 0),\qquad
///     T(\tau) = 1 / (\tfrac12\tau^2 - \tau + 1) \;(\tau \le 0) \f]
/// (times a scale T_0). It is C^2 at tau = 0 (value, slope and curvature all match), strictly
/// increasing, grows quadratically for long durations and tends to 0 for tau -> -inf without
/// exponentials that could overflow.
#pragma once

namespace talon::traj {

/// The duration map with scale @p scale_s (T(0) = scale) [s].
class DurationMap {
 public:
  explicit DurationMap(double scale_s = 1.0) : scale_(scale_s) {}
  /// T(tau) [s].
  double toDuration(double tau) const;
  /// tau(T), the inverse, for T > 0.
  double toTau(double duration_s) const;
  /// dT/dtau [s].
  double derivative(double tau) const;
  /// T(0) [s].
  double scale() const { return scale_; }

 private:
  double scale_;
};

}  // namespace talon::traj
