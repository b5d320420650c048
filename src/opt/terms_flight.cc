// Flight limits of the platform: speed, thrust bounds, tilt and xy body rate (the last three
// through the flatness map's thrust, attitude and body rates).
#include <algorithm>
#include <cmath>

#include "talon/opt/terms.h"

namespace talon::opt {

namespace {

/// ||v_b|| <= v_max, penalized on ||v_b||^2 - v_max^2 [m^2/s^2].
class SpeedLimit final : public SampledTerm {
 public:
  SpeedLimit(double v_max, double lambda) : v_max_(v_max), lambda_(lambda) {}
  Term category() const override { return Term::kSpeed; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"speed_ratio", CheckKind::kRatio, 10, "speed limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (double d = penalty(Term::kSpeed, lambda_, s.v_b.squaredNorm() - v_max_ * v_max_)) {
      g->v_b += 2.0 * d * s.v_b;
      g->active = true;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::max(values[0], s.v_b.norm() / v_max_);
  }

 private:
  double v_max_, lambda_;
};

/// n_min <= n <= n_max for the thrust acceleration n = ||a + g e3|| [m/s^2].
class ThrustLimits final : public SampledTerm {
 public:
  ThrustLimits(double n_min, double n_max, double lambda)
      : n_min_(n_min), n_max_(n_max), lambda_(lambda) {}
  Term category() const override { return Term::kThrust; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"thrust_max_ratio", CheckKind::kRatio, 20, "thrust limit"},
            {"thrust_min_ratio", CheckKind::kRatio, 21, "thrust limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    const double n = s.flat.thrust_acc_m_s2;
    if (double d = penalty(Term::kThrust, lambda_, n - n_max_)) {
      g->flat.thrust_acc += d;
      g->flat_active = true;
    }
    if (double d = penalty(Term::kThrust, lambda_, n_min_ - n)) {
      g->flat.thrust_acc -= d;
      g->flat_active = true;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::max(values[0], s.flat.thrust_acc_m_s2 / n_max_);
    values[1] = std::max(values[1], n_min_ / s.flat.thrust_acc_m_s2);
  }

 private:
  double n_min_, n_max_, lambda_;
};

/// tilt <= tilt_max, penalized on cos(tilt_max) - z_B,z.
class TiltLimit final : public SampledTerm {
 public:
  TiltLimit(double tilt_max_rad, double lambda)
      : tilt_max_(tilt_max_rad), cos_tilt_max_(std::cos(tilt_max_rad)), lambda_(lambda) {}
  Term category() const override { return Term::kTilt; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"tilt_ratio", CheckKind::kRatio, 30, "tilt limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (double d = penalty(Term::kTilt, lambda_, cos_tilt_max_ - s.flat.z_B.z())) {
      g->flat.z_B.z() -= d;
      g->flat_active = true;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::max(values[0], std::acos(std::clamp(s.flat.z_B.z(), -1.0, 1.0)) / tilt_max_);
  }

 private:
  double tilt_max_, cos_tilt_max_, lambda_;
};

/// ||omega_xy|| <= omega_max, penalized on omega_x^2 + omega_y^2 - omega_max^2 [rad^2/s^2].
class BodyRateLimit final : public SampledTerm {
 public:
  BodyRateLimit(double omega_max, double lambda) : omega_max_(omega_max), lambda_(lambda) {}
  Term category() const override { return Term::kBodyRate; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"body_rate_ratio", CheckKind::kRatio, 40, "body-rate limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    const double wx = s.flat.omega_B_rad_s.x(), wy = s.flat.omega_B_rad_s.y();
    if (double d = penalty(Term::kBodyRate, lambda_, wx * wx + wy * wy - omega_max_ * omega_max_)) {
      g->flat.omega_B.x() += 2.0 * d * wx;
      g->flat.omega_B.y() += 2.0 * d * wy;
      g->flat_active = true;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::max(values[0], s.flat.omega_B_rad_s.head<2>().norm() / omega_max_);
  }

 private:
  double omega_max_, lambda_;
};

}  // namespace

SampledTerms flightTerms(const TermContext& c) {
  const robot::PlanningLimits& lim = c.robot.limits;
  const PenaltyWeights& w = c.settings.weights;
  return {
      std::make_shared<SpeedLimit>(lim.speed_max_m_s, w.speed),
      std::make_shared<ThrustLimits>(lim.thrust_acc_min_m_s2, lim.thrust_acc_max_m_s2, w.thrust),
      std::make_shared<TiltLimit>(lim.tilt_max_rad, w.tilt),
      std::make_shared<BodyRateLimit>(lim.body_rate_xy_max_rad_s, w.body_rate)};
}

}  // namespace talon::opt
