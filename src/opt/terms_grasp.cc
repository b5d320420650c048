// The grasp requirements at t_g: end-effector position (`eq:grasp_position_penalty`), velocity
// (`eq:grasp_velocity_penalty`, v_e from `eq:grasp_velocity_decomposition`) and thrust
// direction (`eq:grasp_orientation_penalty`).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "talon/opt/terms.h"

namespace talon::opt {

double graspPositionError(const GraspState& g, const Vec3& grasp_point_W) {
  return (g.ee.p_W - grasp_point_W).norm();
}

double graspVelocityError(const GraspState& g, const Vec3& v_des_W) {
  return (g.ee.v_W - v_des_W).norm();
}

double thrustDirectionError(const GraspState& g, const Vec3& o_des_W) {
  return rad2deg(std::acos(std::clamp(g.flat.z_B.dot(o_des_W), -1.0, 1.0)));
}

double thrustAlignmentPenalty(const GraspState& g, const Vec3& o_W, double gravity, double lambda,
                              GraspGradient* grad) {
  const Vec3 f = g.a_b + gravity * e3();
  const Vec3 r = f - f.norm() * o_W;
  grad->a_b += 2.0 * lambda * (r - g.flat.z_B * o_W.dot(r));
  return lambda * r.squaredNorm();
}

namespace {

/// J = lambda ||q_e(t_g) - q_des(t_g)||^2 on a world end-effector quantity q_e: the position
/// (J_pe, J^(1) on) or the velocity (J_ve with S_v = I, J^(2) on). The target moves with the
/// object: q_des(t_g) = target + shift + rate t_g (the position: the scene's grasp point, the
/// condition's object shift and the object's velocity; the velocity: the scene's relative one plus
/// the object's velocity, rate zero). Static objects have shift and velocity zero.
class GraspMatch final : public GraspTerm {
 public:
  using Quantity = Vec3 robot::EndEffectorState::*;
  using Slot = Vec3 GraspGradient::*;
  /// Which of the object's motion the target follows.
  enum class Follows { kPosition, kVelocity };
  /// Check @p key (rank = @p level) fails with @p failure above criteria.*@p threshold.
  GraspMatch(Term category, int level, Quantity quantity, Slot slot, const Vec3& target_W,
             Follows follows, const scene::Scene& scene, double lambda, std::string key,
             std::string failure, double UsableCriteria::*threshold)
      : category_(category),
        level_(level),
        quantity_(quantity),
        slot_(slot),
        target_W_(target_W),
        follows_(follows),
        scene_(scene),
        lambda_(lambda),
        key_(std::move(key)),
        failure_(std::move(failure)),
        threshold_(threshold) {}
  Term category() const override { return category_; }
  int level() const override { return level_; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {key_, CheckKind::kError, level_, failure_, criteria.*threshold_};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Vec3 d = g.ee.*quantity_ - target(g);
    grad->*slot_ += 2.0 * lambda_ * d;
    if (follows_ == Follows::kPosition && g.condition != nullptr)
      grad->t_g -= 2.0 * lambda_ * d.dot(scene_.objectVelocity(*g.condition));
    return lambda_ * d.squaredNorm();
  }
  double measure(const GraspState& g) const override {
    return (g.ee.*quantity_ - target(g)).norm();
  }

 private:
  Vec3 target(const GraspState& g) const {
    if (g.condition == nullptr) return target_W_;
    const Vec3 v = scene_.objectVelocity(*g.condition);
    if (follows_ == Follows::kVelocity) return target_W_ + v;
    return target_W_ + g.condition->object_shift_m + g.grasp_time_s * v;
  }

  Term category_;
  int level_;
  Quantity quantity_;
  Slot slot_;
  Vec3 target_W_;
  Follows follows_;
  scene::Scene scene_;  // its task (the object's velocity of a condition)
  double lambda_;
  std::string key_, failure_;
  double UsableCriteria::*threshold_;
};

/// J_oe = lambda_o ||f - ||f|| o_des||^2 with f = a + g e3, the thrust per unit mass (so that
/// its weight does not depend on the mass; J^(3) on).
class GraspOrientation final : public GraspTerm {
 public:
  GraspOrientation(const Vec3& o_des_W, double gravity, double lambda)
      : o_des_W_(o_des_W), gravity_(gravity), lambda_(lambda) {}
  Term category() const override { return Term::kGraspOrientation; }
  int level() const override { return 3; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"thrust_direction_deg", CheckKind::kError, 3, "thrust direction error {:.2f} deg",
            criteria.thrust_direction_deg};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    return thrustAlignmentPenalty(g, o_des_W_, gravity_, lambda_, grad);
  }
  double measure(const GraspState& g) const override { return thrustDirectionError(g, o_des_W_); }

 private:
  Vec3 o_des_W_;
  double gravity_, lambda_;
};

}  // namespace

GraspTerms graspTerms(const TermContext& c) {
  const OptimizerSettings& s = c.settings;
  return {
      std::make_shared<GraspMatch>(
          Term::kGraspPosition, 1, &robot::EndEffectorState::p_W, &GraspGradient::p_e_W,
          c.scene.graspPoint(), GraspMatch::Follows::kPosition, c.scene, s.grasp_position_weight,
          "grasp_position_m", "grasp position error {:.4f} m", &UsableCriteria::position_m),
      std::make_shared<GraspMatch>(Term::kGraspVelocity, 2, &robot::EndEffectorState::v_W,
                                   &GraspGradient::v_e_W, c.scene.grasp.v_des_W_m_s,
                                   GraspMatch::Follows::kVelocity, c.scene, s.grasp_velocity_weight,
                                   "grasp_velocity_m_s", "grasp velocity error {:.3f} m/s",
                                   &UsableCriteria::velocity_m_s),
      std::make_shared<GraspOrientation>(c.scene.grasp.o_des_W, c.robot.platform.gravity_m_s2,
                                         s.grasp_orientation_weight)};
}

}  // namespace talon::opt
