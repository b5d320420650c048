// The delta arm: reachability and joint limits (DeltaMargins) and servo rates.
#include <algorithm>
#include <cmath>

#include "talon/opt/terms.h"

namespace talon::opt {

namespace {

/// The end effector inside the arm's workspace and its joints within their limits: the nine
/// margins of DeltaArm::margins (3 discriminant margins, dimensionless; 6 joint-limit margins
/// [rad]), each penalized above 0. Out of an arm's reach its joint angle is undefined, so its
/// joint-limit margins switch off and only its discriminant margin acts.
class ArmFeasibility final : public SampledTerm {
 public:
  ArmFeasibility(const robot::DeltaArmParams& delta, double lambda)
      : arm_(delta),
        joint_min_(delta.joint_min_rad),
        joint_max_(delta.joint_max_rad),
        lambda_(lambda) {}
  Term category() const override { return Term::kArmFeasibility; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"arm_reachable", CheckKind::kHolds, 60, "arm out of its workspace"},
            {"joint_limit_excess", CheckKind::kExcess, 70, "joint limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (!(lambda_ > 0.0) || !(s.arm.margins.maxCoeff() > 0.0)) return;
    for (int k = 0; k < 9; ++k)
      if (double d = penalty(Term::kArmFeasibility, lambda_, s.arm.margins[k])) {
        g->p_D += d * arm_.marginGradient(s.arm, k);
        g->active = true;
      }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    if (!s.arm.reachable) values[0] = 0.0;
    // The excess beyond the nearer limit, relative to the joint range (<= 0 inside).
    const double range = joint_max_ - joint_min_;
    for (int k = 0; k < 3; ++k) {
      const double th = s.arm.joints_rad[k];
      values[1] = std::max(values[1], std::max(joint_min_ - th, th - joint_max_) / range);
    }
  }

 private:
  robot::DeltaArm arm_;
  double joint_min_, joint_max_, lambda_;
};

/// |thetadot_i| <= thetadot_max for each servo, penalized on thetadot_i^2 - thetadot_max^2.
class ServoRateLimit final : public SampledTerm {
 public:
  ServoRateLimit(const robot::DeltaArmParams& delta, double rate_max, double lambda)
      : arm_(delta), rate_max_(rate_max), lambda_(lambda) {}
  Term category() const override { return Term::kServoRate; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"servo_rate_ratio", CheckKind::kRatio, 50, "servo-rate limit"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (!(lambda_ > 0.0)) return;
    const double max2 = rate_max_ * rate_max_;
    for (int k = 0; k < 3; ++k) {
      const double rate = s.arm.rates_rad_s[k];
      if (double d = penalty(Term::kServoRate, lambda_, rate * rate - max2)) {
        Vec3 d_dp, d_dv;
        arm_.rateGradient(s.arm, k, &d_dp, &d_dv);
        g->p_D += 2.0 * d * rate * d_dp;
        g->v_D += 2.0 * d * rate * d_dv;
        g->active = true;
      }
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    // The rates of the IK joints with the joint-rate Jacobian (also where an arm is out of
    // reach, whose penalty rate the optimizer switches off).
    const Vec3 rates = arm_.jointRates(s.p_D, s.v_D, s.arm.joints_rad);
    values[0] = std::max(values[0], rates.cwiseAbs().maxCoeff() / rate_max_);
  }

 private:
  robot::DeltaArm arm_;
  double rate_max_, lambda_;
};

}  // namespace

SampledTerms armTerms(const TermContext& c) {
  const PenaltyWeights& w = c.settings.weights;
  return {std::make_shared<ArmFeasibility>(c.robot.delta, w.arm_feasibility),
          std::make_shared<ServoRateLimit>(c.robot.delta, c.robot.limits.servo_rate_max_rad_s,
                                           w.servo_rate)};
}

}  // namespace talon::opt
