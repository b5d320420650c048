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

/// The lowest point below the grasp point clear of the table tops: before t_g the fingertips
/// (fingertip_below_grasp_m below it, kept finger_margin_m above the tops), after t_g the
/// carried object's bottom (its height minus the grasp depth below it; the object starts on the
/// table, so there is no margin), which the inspection lets dip carried_tolerance_m while the
/// grasp's downward velocity reverses.
class TableClearance final : public SampledTerm {
 public:
  TableClearance(Primitives tables, double fingertip_below, double carried_below,
                 double finger_margin, double lambda)
      : tables_(std::move(tables)),
        fingertip_below_(fingertip_below),
        carried_below_(std::max(fingertip_below, carried_below)),
        finger_margin_(finger_margin),
        lambda_(lambda) {}
  Term category() const override { return Term::kEePenetration; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"ee_table_clearance_m", CheckKind::kClearance, 100, "end effector into the table"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    const double required = s.carrying ? carried_below_ : fingertip_below_ + finger_margin_;
    Vec3 n;
    for (const scene::Primitive& table : tables_)
      if (double d =
              penalty(Term::kEePenetration, lambda_, required - table.signedDistance(s.p_ee_W))) {
        table.signedDistance(s.p_ee_W, &n);
        g->ee_W -= d * n;
      }
  }
  void measure(const SampleState& s, const UsableCriteria& criteria,
               double* values) const override {
    const double below =
        s.carrying ? carried_below_ - criteria.carried_tolerance_m : fingertip_below_;
    for (const scene::Primitive& table : tables_)
      values[0] = std::min(values[0], table.signedDistance(s.p_ee_W) - below);
  }

 private:
  Primitives tables_;
  double fingertip_below_, carried_below_, finger_margin_, lambda_;
};

/// The end effector no deeper into the object than the grasp depth plus a tolerance (the
/// fingers straddle the box from above).
class ObjectPenetration final : public SampledTerm {
 public:
  ObjectPenetration(scene::Primitive object, double allowed_depth, double lambda)
      : object_(std::move(object)), allowed_depth_(allowed_depth), lambda_(lambda) {}
  Term category() const override { return Term::kEePenetration; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {
        {"ee_object_clearance_m", CheckKind::kClearance, 110, "end effector through the object"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (double d = penalty(Term::kEePenetration, lambda_,
                           -allowed_depth_ - object_.signedDistance(s.p_ee_W))) {
      Vec3 n;
      object_.signedDistance(s.p_ee_W, &n);
      g->ee_W -= d * n;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::min(values[0], object_.signedDistance(s.p_ee_W) + allowed_depth_);
  }

 private:
  scene::Primitive object_;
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
  return {std::make_shared<PlatformCollision>(solids, c.robot.platform.collision_radius_m, margin,
                                              w.platform_collision),
          std::make_shared<ArmCollision>(solids, scene.obstacles, c.settings.arm_collision_radius_m,
                                         margin, w.arm_collision),
          std::make_shared<TableClearance>(scene.tables, c.robot.delta.fingertip_below_grasp_m,
                                           scene.object.size_m.z() - scene.grasp.depth_m,
                                           c.settings.finger_margin_m, w.ee_penetration),
          std::make_shared<ObjectPenetration>(scene.objectPrimitive(),
                                              scene.grasp.depth_m + c.settings.object_tolerance_m,
                                              w.ee_penetration),
          std::make_shared<GroundClearance>(scene.ground_z_m, c.robot.platform.collision_radius_m,
                                            margin, w.ground)};
}

}  // namespace talon::opt
