// The grasp requirements at t_g: end-effector position (`eq:grasp_position_penalty`), velocity
// (`eq:grasp_velocity_penalty`, v_e from `eq:grasp_velocity_decomposition`) and thrust
// direction (`eq:grasp_orientation_penalty`).
#include <algorithm>
#include <cmath>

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

namespace {

/// J_pe = lambda_e ||p_e(t_g) - p_des||^2 (J^(1) on).
class GraspPosition final : public GraspTerm {
 public:
  GraspPosition(const Vec3& p_des_W, double lambda) : p_des_W_(p_des_W), lambda_(lambda) {}
  Term category() const override { return Term::kGraspPosition; }
  int level() const override { return 1; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"grasp_position_m", CheckKind::kError, 1, "grasp position error {:.4f} m",
            criteria.position_m};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Vec3 dp = g.ee.p_W - p_des_W_;
    grad->p_e_W += 2.0 * lambda_ * dp;
    return lambda_ * dp.squaredNorm();
  }
  double measure(const GraspState& g) const override { return graspPositionError(g, p_des_W_); }

 private:
  Vec3 p_des_W_;
  double lambda_;
};

/// J_ve = lambda_v ||v_e(t_g) - v_des||^2 (S_v = I; J^(2) on).
class GraspVelocity final : public GraspTerm {
 public:
  GraspVelocity(const Vec3& v_des_W, double lambda) : v_des_W_(v_des_W), lambda_(lambda) {}
  Term category() const override { return Term::kGraspVelocity; }
  int level() const override { return 2; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"grasp_velocity_m_s", CheckKind::kError, 2, "grasp velocity error {:.3f} m/s",
            criteria.velocity_m_s};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Vec3 dv = g.ee.v_W - v_des_W_;
    grad->v_e_W += 2.0 * lambda_ * dv;
    return lambda_ * dv.squaredNorm();
  }
  double measure(const GraspState& g) const override { return graspVelocityError(g, v_des_W_); }

 private:
  Vec3 v_des_W_;
  double lambda_;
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
    const Vec3 f = g.a_b + gravity_ * e3();
    const Vec3 r = f - f.norm() * o_des_W_;
    grad->a_b += 2.0 * lambda_ * (r - g.flat.z_B * o_des_W_.dot(r));
    return lambda_ * r.squaredNorm();
  }
  double measure(const GraspState& g) const override { return thrustDirectionError(g, o_des_W_); }

 private:
  Vec3 o_des_W_;
  double gravity_, lambda_;
};

}  // namespace

GraspTerms graspTerms(const TermContext& c) {
  const OptimizerSettings& s = c.settings;
  return {std::make_shared<GraspPosition>(c.scene.graspPoint(), s.grasp_position_weight),
          std::make_shared<GraspVelocity>(c.scene.grasp.v_des_W_m_s, s.grasp_velocity_weight),
          std::make_shared<GraspOrientation>(c.scene.grasp.o_des_W, c.robot.platform.gravity_m_s2,
                                             s.grasp_orientation_weight)};
}

}  // namespace talon::opt
