// The finger pads as the simulator builds them: the planner's pad clearance sees a pad corner
// in the table where the old fingertip point did not, its gradient matches finite differences
// (position and attitude), and the carried object must lift off the table after the grasp.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

#include "talon/opt/residual.h"
#include "talon/opt/terms.h"

namespace talon::opt {
namespace {

const SampledTerm& termWithCheck(const SampledTerms& terms, const std::string& key) {
  for (const auto& t : terms)
    for (const CheckSpec& c : t->checks(UsableCriteria{}))
      if (c.key == key) return *t;
  throw std::runtime_error("no term with check " + key);
}

struct Fixture {
  robot::RobotParams robot;
  scene::Scene scene = scene::Scene::defaultScene();
  OptimizerSettings settings;
  SampledTerms terms = collisionTerms({robot, scene, settings});
};

double measured(const SampledTerm& t, const SampleState& s) {
  double v = std::numeric_limits<double>::infinity();
  t.measure(s, UsableCriteria{}, &v);
  return v;
}

double cost(const SampledTerm& t, const SampleState& s, SampleGradient* g) {
  TermValues values{};
  Penalty penalty(1.0, 1e-3, &values);
  SampleGradient unused;
  t.penalize(s, penalty, g != nullptr ? g : &unused);
  return penalty.cost();
}

// The grasp point 3 cm beside the table's +y edge at the table-top height: the pad on the
// table's side reaches 5.9 cm sideways and 2 cm down, so its inner bottom corner (y 0.271,
// z 0.73) is 2 cm inside the 0.75 m high table, while the grasp point and the fingertip below
// it are 3 cm clear.
TEST(PadClearance, SeesThePadCornerInTheTable) {
  const Fixture f;
  const SampledTerm& pad = termWithCheck(f.terms, "pad_clearance_m");
  SampleState s;
  s.p_ee_W = Vec3(0.0, 0.33, 0.75);
  EXPECT_NEAR(f.scene.tables[0].signedDistance(s.p_ee_W - Vec3(0, 0, 0.02)), 0.03, 1e-12);
  EXPECT_NEAR(measured(pad, s), -0.02, 1e-12);
  // Far above the table every corner is clear by more than the margin: no cost.
  SampleState high = s;
  high.p_ee_W.z() = 1.2;
  EXPECT_GT(measured(pad, high), f.settings.pad_margin_m);
  EXPECT_EQ(cost(pad, high, nullptr), 0.0);
  EXPECT_GT(cost(pad, s, nullptr), 0.0);
}

TEST(PadClearance, GradientMatchesFiniteDifferences) {
  const Fixture f;
  const SampledTerm& pad = termWithCheck(f.terms, "pad_clearance_m");
  SampleState s;
  s.p_ee_W = Vec3(0.01, 0.335, 0.752);
  s.flat.R_WB = Eigen::AngleAxisd(0.2, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  SampleGradient g;
  ASSERT_GT(cost(pad, s, &g), 0.0);
  ASSERT_TRUE(g.flat_active);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    SampleState a = s, b = s;
    a.p_ee_W[k] += h;
    b.p_ee_W[k] -= h;
    const double fd = (cost(pad, a, nullptr) - cost(pad, b, nullptr)) / (2 * h);
    EXPECT_NEAR(g.ee_W[k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << k;
  }
  // Attitude: along R(theta) = exp(theta [w]x) R, dcost/dtheta = <dcost/dR, [w]x R>.
  for (const Vec3& w :
       {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3(0.2, 0.7, -0.4).normalized())}) {
    SampleState a = s, b = s;
    a.flat.R_WB = Eigen::AngleAxisd(h, w).toRotationMatrix() * s.flat.R_WB;
    b.flat.R_WB = Eigen::AngleAxisd(-h, w).toRotationMatrix() * s.flat.R_WB;
    const double fd = (cost(pad, a, nullptr) - cost(pad, b, nullptr)) / (2 * h);
    Mat3 W;
    W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
    const double analytic = (g.flat.R_WB.array() * (W * s.flat.R_WB).array()).sum();
    EXPECT_NEAR(analytic, fd, 1e-5 * std::max(1.0, std::abs(fd)));
  }
}

// After t_g the carried box's bottom must rise liftoff_margin_m above the table top within
// liftoff_distance_m of horizontal travel: at the grasp point itself nothing is required, half
// way half the margin, beyond it the whole margin; the ramp's gradient matches differences.
TEST(CarriedClearance, TheBoxLiftsOffWithinTheStatedDistance) {
  const Fixture f;
  const SampledTerm& carried = termWithCheck(f.terms, "carried_clearance_m");
  const double below = f.scene.object.size_m.z() - f.scene.grasp.depth_m;
  const Vec3 g = f.scene.graspPoint();
  const double margin = f.settings.liftoff_margin_m, dist = f.settings.liftoff_distance_m;
  SampleState s;
  s.carrying = true;
  UsableCriteria strict;
  strict.carried_tolerance_m = 0.0;
  const auto clearance = [&](const Vec3& p) {
    SampleState t = s;
    t.p_ee_W = p;
    double v = std::numeric_limits<double>::infinity();
    carried.measure(t, strict, &v);
    return v;
  };
  // The box bottom exactly on the table top (z 0.75).
  EXPECT_NEAR(clearance(g), 0.0, 1e-12);
  EXPECT_NEAR(clearance(g + Vec3(0.5 * dist, 0, 0)), -0.5 * margin, 1e-12);
  EXPECT_NEAR(clearance(g + Vec3(0.2, 0, margin)), 0.0, 1e-12);
  EXPECT_NEAR(g.z() - below, 0.75, 1e-12);
  // Not carrying: no requirement.
  SampleState before;
  before.p_ee_W = g + Vec3(0.1, 0, -0.01);
  EXPECT_EQ(cost(carried, before, nullptr), 0.0);
  // The gradient, on the ramp.
  s.p_ee_W = g + Vec3(0.03, 0.02, 0.001);
  SampleGradient grad;
  ASSERT_GT(cost(carried, s, &grad), 0.0);
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    SampleState a = s, b = s;
    a.p_ee_W[k] += h;
    b.p_ee_W[k] -= h;
    const double fd = (cost(carried, a, nullptr) - cost(carried, b, nullptr)) / (2 * h);
    EXPECT_NEAR(grad.ee_W[k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << k;
  }
}

}  // namespace
}  // namespace talon::opt
