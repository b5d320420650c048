// Collisions with the scene: the platform sphere, the arm (a sphere at its midpoint) and the
// end effector against the tables and obstacles, the end effector against the object, and the
// ground. Distances are the primitives' signed distances; the penalties keep the planner's
// collision margin, the inspection's clearances are beyond physical contact.
#include <algorithm>
#include <limits>

#include "talon/opt/terms.h"

namespace talon::opt {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Primitives = std::vector<scene::Primitive>;

/// The smallest signed distance of @p p to @p primitives (+inf when there are none).
double nearest(const Primitives& primitives, const Vec3& p) {
  double d = kInf;
  for (const scene::Primitive& prim : primitives)
    d = std::min(d, prim.signedDistance(p));
  return d;
}

/// The platform sphere (collision radius) clear of the tables and obstacles by the margin.
class PlatformCollision final : public SampledTerm {
 public:
  PlatformCollision(Primitives solids, double radius, double margin, double lambda)
      : solids_(std::move(solids)), radius_(radius), margin_(margin), lambda_(lambda) {}
  Term category() const override { return Term::kPlatformCollision; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"platform_clearance_m", CheckKind::kClearance, 80, "platform collision"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    Vec3 n;
    for (const scene::Primitive& prim : solids_)
      if (double d = penalty(Term::kPlatformCollision, lambda_,
                             radius_ + margin_ - prim.signedDistance(s.p_b))) {
        prim.signedDistance(s.p_b, &n);
        g->p_b -= d * n;
        g->active = true;
      }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::min(values[0], nearest(solids_, s.p_b) - radius_);
  }

 private:
  Primitives solids_;
  double radius_, margin_, lambda_;
};

/// The arm clear of the scene: a sphere around its midpoint against the tables and obstacles,
/// and the end effector against the obstacles (the tables have their own term: the fingers go
/// down to the object on them).
class ArmCollision final : public SampledTerm {
 public:
  ArmCollision(Primitives solids, Primitives obstacles, double radius, double margin, double lambda)
      : solids_(std::move(solids)),
        obstacles_(std::move(obstacles)),
        radius_(radius),
        margin_(margin),
        lambda_(lambda) {}
  Term category() const override { return Term::kArmCollision; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"arm_clearance_m", CheckKind::kClearance, 90, "arm collision"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    Vec3 n;
    for (const scene::Primitive& prim : solids_)
      if (double d = penalty(Term::kArmCollision, lambda_,
                             radius_ + margin_ - prim.signedDistance(s.p_mid_W))) {
        prim.signedDistance(s.p_mid_W, &n);
        g->mid_W -= d * n;
      }
    for (const scene::Primitive& prim : obstacles_)
      if (double d =
              penalty(Term::kArmCollision, lambda_, margin_ - prim.signedDistance(s.p_ee_W))) {
        prim.signedDistance(s.p_ee_W, &n);
        g->ee_W -= d * n;
      }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::min(values[0], nearest(solids_, s.p_mid_W) - radius_);
    for (const scene::Primitive& prim : obstacles_)
      values[0] = std::min(values[0], prim.signedDistance(s.p_ee_W));
  }

 private:
  Primitives solids_, obstacles_;
  double radius_, margin_, lambda_;
};

/// The open finger pads (their 16 corners, robot::padCorners, rigid with the end plate, which
/// keeps the platform's attitude) clear of the tables and obstacles by the pad margin, before
/// and after t_g. A primitive farther from the grasp point than the pads reach plus the margin
/// is skipped (signed distances are 1-Lipschitz, so no corner can be within the margin).
class PadClearance final : public SampledTerm {
 public:
  PadClearance(Primitives solids, std::vector<Vec3> corners, double margin, double lambda)
      : solids_(std::move(solids)), corners_(std::move(corners)), margin_(margin), lambda_(lambda) {
    for (const Vec3& c : corners_)
      reach_ = std::max(reach_, c.norm());
  }
  Term category() const override { return Term::kEePenetration; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"pad_clearance_m", CheckKind::kClearance, 100, "finger pad into the table"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    Vec3 n;
    for (const scene::Primitive& prim : solids_) {
      if (prim.signedDistance(s.p_ee_W) > reach_ + margin_) continue;
      for (const Vec3& c : corners_) {
        const Vec3 p = s.p_ee_W + s.flat.R_WB * c;
        const double d = prim.signedDistance(p, &n);
        if (const double v = penalty(Term::kEePenetration, lambda_, margin_ - d)) {
          g->ee_W -= v * n;
          g->flat.R_WB -= v * n * c.transpose();
          g->flat_active = true;
        }
      }
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    for (const scene::Primitive& prim : solids_)
      for (const Vec3& c : corners_)
        values[0] = std::min(values[0], prim.signedDistance(s.p_ee_W + s.flat.R_WB * c));
  }

 private:
  Primitives solids_;
  std::vector<Vec3> corners_;
  double margin_, lambda_, reach_ = 0.0;
};

/// How far the object's motion has moved it at sample @p s (the condition's shift and velocity;
/// none for a static object or a state evaluated without a condition) [m], and its velocity.
Vec3 objectDisplacement(const scene::Scene& scene, const SampleState& s) {
  return s.condition == nullptr
             ? Vec3::Zero()
             : Vec3(s.condition->object_shift_m + s.t_s * scene.objectVelocity(*s.condition));
}
Vec3 objectVelocity(const scene::Scene& scene, const SampleState& s) {
  return s.condition == nullptr ? Vec3::Zero() : scene.objectVelocity(*s.condition);
}

/// While carried (the grasp: after t_g; the place: until t_g), the object's bottom face (its
/// centre and four corners, where the object is held: scene::carriedBottom) above the table
/// tops by the lift-off margin, ramped in
/// over the lift-off distance of horizontal travel from the grasp (release) point:
/// required(h) = margin min(1, h / distance). The inspection lets it dip
/// carried_tolerance_m below that while the grasp's downward velocity reverses (the pads slide
/// down the box; it rests on the table).
class CarriedClearance final : public SampledTerm {
 public:
  /// @p bottom_B: the points of the object's bottom face from the grasp point (its centre and
  /// corners, where the object is held). The ramp's distance is measured from where the grasp
  /// point of @p scene is at the sample's time (scene::Scene::graspPointAt: a moving object's
  /// support moves on; the static grasp point otherwise).
  CarriedClearance(Primitives tables, std::vector<Vec3> bottom, const scene::Scene& scene,
                   double margin, double distance, double lambda)
      : tables_(std::move(tables)),
        bottom_(std::move(bottom)),
        scene_(scene),
        grasp_point_W_(scene.graspPoint()),
        margin_(margin),
        distance_(distance),
        lambda_(lambda) {}
  Term category() const override { return Term::kEePenetration; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {
        {"carried_clearance_m", CheckKind::kClearance, 105, "carried object too close to a table"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (!s.carrying) return;
    const Vec2 dxy = (s.p_ee_W - grasp_point_W_ - objectDisplacement(scene_, s)).head<2>();
    const double h = dxy.norm();
    const bool ramping = h < distance_;
    const double required = margin_ * (ramping ? h / distance_ : 1.0);
    const Vec2 v_xy = objectVelocity(scene_, s).head<2>();
    Vec3 n;
    for (const Vec3& point : bottom_) {
      const Vec3 bottom = s.p_ee_W + point;
      for (const scene::Primitive& table : tables_)
        if (const double v = penalty(Term::kEePenetration, lambda_,
                                     required - table.signedDistance(bottom, &n))) {
          g->ee_W -= v * n;
          if (ramping && h > 1e-12) {
            g->ee_W.head<2>() += v * margin_ / distance_ * dxy / h;
            g->t -= v * margin_ / distance_ * dxy.dot(v_xy) / h;
          }
        }
    }
  }
  void measure(const SampleState& s, const UsableCriteria& criteria,
               double* values) const override {
    if (!s.carrying) return;
    const double h = (s.p_ee_W - grasp_point_W_ - objectDisplacement(scene_, s)).head<2>().norm();
    const double required = margin_ * std::min(1.0, h / distance_) - criteria.carried_tolerance_m;
    for (const Vec3& point : bottom_)
      for (const scene::Primitive& table : tables_)
        values[0] = std::min(values[0], table.signedDistance(s.p_ee_W + point) - required);
  }

 private:
  Primitives tables_;
  std::vector<Vec3> bottom_;
  scene::Scene scene_;  // the object's motion
  Vec3 grasp_point_W_;
  double margin_, distance_, lambda_;
};

/// The end effector no deeper into the object than the grasp depth plus a tolerance (the
/// fingers straddle the box from above).
class ObjectPenetration final : public SampledTerm {
 public:
  /// @p scene: its object, which moves with the condition's shift and velocity (the moving task).
  ObjectPenetration(const scene::Scene& scene, double allowed_depth, double lambda)
      : object_(scene.objectPrimitive()),
        scene_(scene),
        allowed_depth_(allowed_depth),
        lambda_(lambda) {}
  Term category() const override { return Term::kEePenetration; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {
        {"ee_object_clearance_m", CheckKind::kClearance, 110, "end effector through the object"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    const Vec3 v = objectVelocity(scene_, s);
    const Vec3 q = s.p_ee_W - objectDisplacement(scene_, s);
    if (double d =
            penalty(Term::kEePenetration, lambda_, -allowed_depth_ - object_.signedDistance(q))) {
      Vec3 n;
      object_.signedDistance(q, &n);
      g->ee_W -= d * n;
      g->t += d * n.dot(v);
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    const Vec3 q = s.p_ee_W - objectDisplacement(scene_, s);
    values[0] = std::min(values[0], object_.signedDistance(q) + allowed_depth_);
  }

 private:
  scene::Primitive object_;
  scene::Scene scene_;  // the object's motion
  double allowed_depth_, lambda_;
};

/// The platform sphere and the end effector above the ground.
class GroundClearance final : public SampledTerm {
 public:
  GroundClearance(double ground_z, double radius, double margin, double lambda)
      : ground_z_(ground_z), radius_(radius), margin_(margin), lambda_(lambda) {}
  Term category() const override { return Term::kGround; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"ground_clearance_m", CheckKind::kClearance, 120, "ground collision"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (double d = penalty(Term::kGround, lambda_, ground_z_ + radius_ + margin_ - s.p_b.z())) {
      g->p_b.z() -= d;
      g->active = true;
    }
    if (double d = penalty(Term::kGround, lambda_, ground_z_ + margin_ - s.p_ee_W.z()))
      g->ee_W.z() -= d;
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::min({values[0], s.p_b.z() - ground_z_ - radius_, s.p_ee_W.z() - ground_z_});
  }

 private:
  double ground_z_, radius_, margin_, lambda_;
};

}  // namespace

SampledTerms collisionTerms(const TermContext& c) {
  const scene::Scene& scene = c.scene;
  const PenaltyWeights& w = c.settings.weights;
  const double margin = c.robot.limits.collision_margin_m;
  Primitives solids = scene.tables;
  solids.insert(solids.end(), scene.obstacles.begin(), scene.obstacles.end());
  SampledTerms terms{
      std::make_shared<PlatformCollision>(solids, c.robot.platform.collision_radius_m, margin,
                                          w.platform_collision),
      std::make_shared<ArmCollision>(solids, scene.obstacles, c.settings.arm_collision_radius_m,
                                     margin, w.arm_collision),
      std::make_shared<PadClearance>(solids, robot::padCorners(c.robot), c.settings.pad_margin_m,
                                     w.ee_penetration)};
  // The object's terms: carried clear of the tables (the grasp after t_g, the place until t_g),
  // its resting (target) pose not pierced.
  if (scene.hasObject()) {
    terms.push_back(std::make_shared<CarriedClearance>(
        scene.tables, scene::carriedBottom(scene), scene, c.settings.liftoff_margin_m,
        c.settings.liftoff_distance_m, w.ee_penetration));
    terms.push_back(std::make_shared<ObjectPenetration>(
        scene, scene.grasp.depth_m + c.settings.object_tolerance_m, w.ee_penetration));
  }
  terms.push_back(std::make_shared<GroundClearance>(
      scene.ground_z_m, c.robot.platform.collision_radius_m, margin, w.ground));
  return terms;
}

}  // namespace talon::opt
