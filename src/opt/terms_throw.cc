// The throw task's requirements (scene task throw; the paper's Throw, Discussion): at the
// release time t_g the ball (held at the end effector's grasp point) leaves with the end
// effector's world position p and velocity v and flies ballistically; it must pass the
// basket's aim (scene::BasketPose::aim: above the basket's centre, its bottom at the rim)
// descending at least entry_angle_min_deg steep. Along the trajectory the robot clears the
// basket. What the ball does after it passes the rim's plane (bouncing off a wall, out again)
// is not modelled: that is the simulator's retention event, and the critic's to learn.
//
// The flight: z(t) = p_z + v_z t - g t^2 / 2 reaches the aim's height z_a descending at
// t* = (v_z + sqrt(D)) / g with D = v_z^2 + 2 g (p_z - z_a), where it is at p_xy + t* v_xy
// with vertical speed -sqrt(D). A throw whose apex lies below z_a + kApexM (D < D0) is treated
// as if D were D0, plus lambda ((D0 - D) / 2g)^2 on the shortfall (C1 at D0).
#include <algorithm>
#include <cmath>

#include "talon/core/error.h"
#include "talon/opt/terms.h"

namespace talon::opt {

namespace {

constexpr double kApexM = 0.05;  // the apex at least this far above the aim's height [m]

/// The ballistic flight of a ball released at the end effector's state in @p g.
struct Flight {
  double d = 0.0;            ///< D, clamped to D0 from below
  double shortfall = 0.0;    ///< (D0 - D) / 2g when D < D0, else 0 [m]
  double t = 0.0;            ///< t* [s]
  Vec2 miss = Vec2::Zero();  ///< p_xy + t* v_xy - aim_xy [m]
  // Derivatives of t* and of the shortfall with respect to p_z and v_z (0 where clamped).
  double dt_dpz = 0.0, dt_dvz = 0.0, ds_dpz = 0.0, ds_dvz = 0.0;
  double dsqrtd_dpz = 0.0, dsqrtd_dvz = 0.0;  ///< of sqrt(D)
};

Flight flightOf(const GraspState& g, const Vec3& aim, double gravity) {
  Flight f;
  const Vec3& p = g.ee.p_W;
  const Vec3& v = g.ee.v_W;
  const double d = v.z() * v.z() + 2.0 * gravity * (p.z() - aim.z());
  const double d0 = 2.0 * gravity * kApexM;
  double dd_dpz = 2.0 * gravity, dd_dvz = 2.0 * v.z();
  if (d < d0) {
    f.shortfall = (d0 - d) / (2.0 * gravity);
    f.ds_dpz = -dd_dpz / (2.0 * gravity);
    f.ds_dvz = -dd_dvz / (2.0 * gravity);
    f.d = d0;
    dd_dpz = dd_dvz = 0.0;
  } else {
    f.d = d;
  }
  const double r = std::sqrt(f.d);
  f.t = (v.z() + r) / gravity;
  f.dsqrtd_dpz = 0.5 * dd_dpz / r;
  f.dsqrtd_dvz = 0.5 * dd_dvz / r;
  f.dt_dpz = f.dsqrtd_dpz / gravity;
  f.dt_dvz = (1.0 + f.dsqrtd_dvz) / gravity;
  f.miss = p.head<2>() + f.t * v.head<2>() - aim.head<2>();
  return f;
}

const scene::Condition& conditionOf(const scene::Condition* c) {
  TALON_DEMAND(c != nullptr, "throw terms: the state has no condition");
  return *c;
}

/// J = lambda (||miss||^2 + shortfall^2) (J^(1) on): the ball's rim-plane crossing at the aim.
class ThrowLanding final : public GraspTerm {
 public:
  ThrowLanding(const scene::Scene& scene, double gravity, double lambda)
      : scene_(scene), gravity_(gravity), lambda_(lambda) {}
  Term category() const override { return Term::kThrowLanding; }
  int level() const override { return 1; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"throw_landing_m", CheckKind::kError, 1, "ball misses the basket's aim by {:.4f} m",
            criteria.position_m};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Flight f = flightOf(g, aim(g), gravity_);
    const Vec2 v_xy = g.ee.v_W.head<2>();
    // d miss / d p = [I_2 | t_pz v_xy], d miss / d v = [t I_2 | t_vz v_xy].
    const Vec2 m = 2.0 * lambda_ * f.miss;
    grad->p_e_W.head<2>() += m;
    grad->p_e_W.z() += m.dot(v_xy) * f.dt_dpz + 2.0 * lambda_ * f.shortfall * f.ds_dpz;
    grad->v_e_W.head<2>() += f.t * m;
    grad->v_e_W.z() += m.dot(v_xy) * f.dt_dvz + 2.0 * lambda_ * f.shortfall * f.ds_dvz;
    return lambda_ * (f.miss.squaredNorm() + f.shortfall * f.shortfall);
  }
  double measure(const GraspState& g) const override {
    const Flight f = flightOf(g, aim(g), gravity_);
    return std::hypot(f.miss.norm(), f.shortfall);
  }

 private:
  Vec3 aim(const GraspState& g) const {
    return scene_.basketPose(conditionOf(g.condition)).aim(scene_.basket.ball_radius_m);
  }
  scene::Scene scene_;
  double gravity_, lambda_;
};

/// J = lambda max(0, tan(theta_min) |v_xy| - sqrt(D))^2 (J^(2) on): the ball descends through
/// the rim's plane at least theta_min steep.
class ThrowEntry final : public GraspTerm {
 public:
  ThrowEntry(const scene::Scene& scene, double gravity, double lambda)
      : scene_(scene),
        gravity_(gravity),
        lambda_(lambda),
        tan_min_(std::tan(deg2rad(scene.basket.entry_angle_min_deg))) {}
  Term category() const override { return Term::kThrowEntry; }
  int level() const override { return 2; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"throw_entry_deg", CheckKind::kError, 2,
            "ball descends {:.2f} deg shallower than the entry angle",
            criteria.thrust_direction_deg};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Flight f = flightOf(g, aim(g), gravity_);
    const Vec2 v_xy = g.ee.v_W.head<2>();
    const double h = v_xy.norm();
    const double r = tan_min_ * h - std::sqrt(f.d);
    if (r <= 0.0 || h == 0.0) return 0.0;
    const double k = 2.0 * lambda_ * r;
    grad->v_e_W.head<2>() += k * tan_min_ * v_xy / h;
    grad->p_e_W.z() -= k * f.dsqrtd_dpz;
    grad->v_e_W.z() -= k * f.dsqrtd_dvz;
    return lambda_ * r * r;
  }
  double measure(const GraspState& g) const override {
    const Flight f = flightOf(g, aim(g), gravity_);
    const double angle = rad2deg(std::atan2(std::sqrt(f.d), g.ee.v_W.head<2>().norm()));
    return std::max(0.0, scene_.basket.entry_angle_min_deg - angle);
  }

 private:
  Vec3 aim(const GraspState& g) const {
    return scene_.basketPose(conditionOf(g.condition)).aim(scene_.basket.ball_radius_m);
  }
  scene::Scene scene_;
  double gravity_, lambda_, tan_min_;
};

}  // namespace

SampledTerms throwTerms(const TermContext& c) {
  const ThrowTermSettings& t = c.settings.basket;
  return {taskBoxClearance(c, t.margin_m, t.clearance_weight, Term::kBasketClearance,
                           {"basket_clearance_m", CheckKind::kClearance, 75, "basket collision"})};
}

GraspTerms throwKeyTerms(const TermContext& c) {
  const ThrowTermSettings& t = c.settings.basket;
  const double gravity = c.robot.platform.gravity_m_s2;
  return {std::make_shared<ThrowLanding>(c.scene, gravity, t.landing_weight),
          std::make_shared<ThrowEntry>(c.scene, gravity, t.entry_weight)};
}

}  // namespace talon::opt
