// The gate task's requirements (scene task gate; the paper's Tilted Gate, Discussion): at the
// crossing time t_g the platform at its crossing point and its thrust axis along the gate's
// short axis; along the trajectory the platform, the arm and the open gripper clear of the
// gate's four bars. The gate's attitude comes from the condition (scene::Scene::gatePose), its
// shape from the scene, the robot's from the spheres the MJCF geometry defines
// (robot::platformSpheres, robot::effectorSpheres).
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "talon/core/error.h"
#include "talon/opt/terms.h"

namespace talon::opt {

namespace {

const scene::Condition& conditionOf(const scene::Condition* c) {
  TALON_DEMAND(c != nullptr, "gate terms: the state has no condition");
  return *c;
}

/// J = lambda ||p_b(t_g) - p_cross||^2 (J^(1) on), p_cross the gate's crossing point for the
/// robot's folded profile (scene::GatePose::crossingPoint).
class GatePosition final : public GraspTerm {
 public:
  GatePosition(const scene::Scene& scene, double profile_mid_z, double lambda)
      : scene_(scene), profile_mid_z_(profile_mid_z), lambda_(lambda) {}
  Term category() const override { return Term::kGatePosition; }
  int level() const override { return 1; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"gate_position_m", CheckKind::kError, 1, "gate crossing position error {:.4f} m",
            criteria.position_m};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    const Vec3 d = g.p_b - target(g);
    grad->p_b += 2.0 * lambda_ * d;
    return lambda_ * d.squaredNorm();
  }
  double measure(const GraspState& g) const override { return (g.p_b - target(g)).norm(); }

 private:
  Vec3 target(const GraspState& g) const {
    return scene_.gatePose(conditionOf(g.condition)).crossingPoint(profile_mid_z_);
  }
  scene::Scene scene_;
  double profile_mid_z_, lambda_;
};

/// J = lambda ||f - ||f|| z_G||^2 with f = a + g e3 (the grasp's orientation term with the
/// gate's short axis as the direction; J^(3) on).
class GateOrientation final : public GraspTerm {
 public:
  GateOrientation(const scene::Scene& scene, double gravity, double lambda)
      : scene_(scene), gravity_(gravity), lambda_(lambda) {}
  Term category() const override { return Term::kGateOrientation; }
  int level() const override { return 3; }
  CheckSpec check(const UsableCriteria& criteria) const override {
    return {"gate_thrust_axis_deg", CheckKind::kError, 3,
            "thrust axis {:.2f} deg off the gate's short axis", criteria.thrust_direction_deg};
  }
  double penalize(const GraspState& g, GraspGradient* grad) const override {
    return thrustAlignmentPenalty(g, axis(g), gravity_, lambda_, grad);
  }
  double measure(const GraspState& g) const override { return thrustDirectionError(g, axis(g)); }

 private:
  Vec3 axis(const GraspState& g) const {
    return scene_.gatePose(conditionOf(g.condition)).shortAxis();
  }
  scene::Scene scene_;
  double gravity_, lambda_;
};

/// Every collision sphere of the platform (body frame), of the gripper (about the end
/// effector, F_D) and the arm's midpoint sphere clear of every box the condition places
/// (scene::Scene::taskBoxes: the gate's bars, the basket) by the margin.
class TaskBoxClearance final : public SampledTerm {
 public:
  TaskBoxClearance(const scene::Scene& scene, std::vector<robot::CollisionSphere> platform,
                   std::vector<robot::CollisionSphere> effector, double arm_radius, double margin,
                   double lambda, Term category, CheckSpec check)
      : scene_(scene),
        platform_(std::move(platform)),
        effector_(std::move(effector)),
        arm_radius_(arm_radius),
        margin_(margin),
        lambda_(lambda),
        category_(category),
        check_(std::move(check)) {
    // Beyond this distance of the platform from the boxes' bound nothing can touch them.
    double robot_reach = arm_radius_;
    for (const auto* list : {&platform_, &effector_})
      for (const robot::CollisionSphere& s : *list)
        robot_reach = std::max(robot_reach, s.center_m.norm() + s.radius_m);
    const auto [center, radius] = scene.taskBoxesBound();
    bound_center_ = center;
    // The effector spheres hang below the platform by at most the arm's reach.
    reach_ = radius + robot_reach + kArmReachM + margin_;
  }
  Term category() const override { return category_; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override { return {check_}; }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    Vec3 n;
    forEachSphere(s, [&](const Vec3& p, double radius, const scene::OrientedBox& bar, Part part,
                         const Vec3* offset) {
      if (double d = penalty(category_, lambda_, radius + margin_ - bar.signedDistance(p))) {
        bar.signedDistance(p, &n);
        Vec3& slot = part == Part::kPlatform   ? g->p_b
                     : part == Part::kEffector ? g->ee_W
                                               : g->mid_W;
        slot -= d * n;
        if (offset != nullptr) {
          g->flat.R_WB -= d * n * offset->transpose();
          g->flat_active = true;
        }
        g->active = true;
      }
    });
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    forEachSphere(
        s, [&](const Vec3& p, double radius, const scene::OrientedBox& bar, Part, const Vec3*) {
          values[0] = std::min(values[0], bar.signedDistance(p) - radius);
        });
  }

 private:
  /// Where a sphere's gradient goes: the platform position, the end effector or the arm's
  /// midpoint (the evaluation chains the last two through the attitude and the arm).
  enum class Part { kPlatform, kEffector, kMidpoint };
  /// Calls @p f(centre, radius, box, part, body-frame offset or nullptr) for every sphere and
  /// box at @p s, unless the platform is too far from the boxes for any to touch.
  template <class F>
  void forEachSphere(const SampleState& s, F&& f) const {
    if ((s.p_b - bound_center_).norm() > reach_) return;
    const std::vector<scene::OrientedBox> boxes = scene_.taskBoxes(conditionOf(s.condition));
    const Mat3& R = s.flat.R_WB;
    auto visit = [&](const Vec3& p, double radius, Part part, const Vec3* offset) {
      for (const scene::OrientedBox& box : boxes)
        f(p, radius, box, part, offset);
    };
    for (const robot::CollisionSphere& c : platform_)
      visit(s.p_b + R * c.center_m, c.radius_m, Part::kPlatform, &c.center_m);
    for (const robot::CollisionSphere& c : effector_)
      visit(s.p_ee_W + R * c.center_m, c.radius_m, Part::kEffector, &c.center_m);
    visit(s.p_mid_W, arm_radius_, Part::kMidpoint, nullptr);
  }

  static constexpr double kArmReachM = 0.5;  // beyond any end-effector position in F_D
  scene::Scene scene_;
  std::vector<robot::CollisionSphere> platform_, effector_;
  double arm_radius_, margin_, lambda_;
  Term category_;
  CheckSpec check_;
  Vec3 bound_center_ = Vec3::Zero();
  double reach_ = std::numeric_limits<double>::infinity();
};

}  // namespace

std::shared_ptr<const SampledTerm> taskBoxClearance(const TermContext& c, double margin_m,
                                                    double weight, Term category, CheckSpec check) {
  return std::make_shared<TaskBoxClearance>(
      c.scene, robot::platformSpheres(c.robot), robot::effectorSpheres(c.robot),
      c.settings.arm_collision_radius_m, margin_m, weight, category, std::move(check));
}

SampledTerms gateTerms(const TermContext& c) {
  const GateTermSettings& g = c.settings.gate;
  return {taskBoxClearance(c, g.margin_m, g.clearance_weight, Term::kGateClearance,
                           {"gate_clearance_m", CheckKind::kClearance, 75, "gate bar collision"})};
}

GraspTerms gateKeyTerms(const TermContext& c) {
  const GateTermSettings& g = c.settings.gate;
  return {
      std::make_shared<GatePosition>(c.scene, robot::foldedProfileMidZ(c.robot), g.position_weight),
      std::make_shared<GateOrientation>(c.scene, c.robot.platform.gravity_m_s2,
                                        g.orientation_weight)};
}

}  // namespace talon::opt
