#include "talon/robot/end_effector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "talon/core/rng.h"

namespace talon::robot {
namespace {

TEST(EndEffector, HoverIsATranslation) {
  const RobotParams params;
  const EndEffectorKinematics ee(params);
  const Vec3 p_b(1, 2, 3), p_D(0.01, -0.02, -0.15), v_D(0.1, 0, -0.2);
  const EndEffectorState s = ee.evaluate(p_b, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), p_D, v_D);
  EXPECT_LE((s.p_W - (p_b + params.platform.p_B_D_m + p_D)).norm(), 1e-15);
  EXPECT_LE((s.v_W - v_D).norm(), 1e-15);
  EXPECT_LE(s.v_rot_W.norm(), 1e-15);
}

TEST(EndEffector, VelocityIsTheTimeDerivativeOfPosition) {
  // Platform and arm along smooth curves; v_e must equal d p_e / dt.
  const RobotParams params;
  const EndEffectorKinematics ee(params);
  auto pb = [](double t) { return Vec3(std::sin(t), 0.5 * std::cos(2 * t), 0.3 * t * t); };
  auto vb = [](double t) { return Vec3(std::cos(t), -std::sin(2 * t), 0.6 * t); };
  auto ab = [](double t) { return Vec3(-std::sin(t), -2 * std::cos(2 * t), 0.6); };
  auto jb = [](double t) { return Vec3(-std::cos(t), 4 * std::sin(2 * t), 0.0); };
  auto pd = [](double t) {
    return Vec3(0.02 * std::sin(3 * t), 0.01 * t, -0.12 - 0.05 * std::sin(t));
  };
  auto vd = [](double t) { return Vec3(0.06 * std::cos(3 * t), 0.01, -0.05 * std::cos(t)); };
  auto pe = [&](double t) { return ee.evaluate(pb(t), vb(t), ab(t), jb(t), pd(t), vd(t)).p_W; };
  for (double t : {0.1, 0.7, 1.6}) {
    const double h = 1e-6;
    const Vec3 fd = (pe(t + h) - pe(t - h)) / (2 * h);
    const EndEffectorState s = ee.evaluate(pb(t), vb(t), ab(t), jb(t), pd(t), vd(t));
    EXPECT_LE((s.v_W - fd).norm(), 1e-8) << t;
    EXPECT_LE((s.v_W - (vb(t) + s.v_arm_W + s.v_rot_W)).norm(), 1e-15);
  }
}

TEST(EndEffector, GradientsMatchFiniteDifferences) {
  const RobotParams params;
  const EndEffectorKinematics ee(params);
  Rng rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec3 w_p = rng.normalVector(3), w_v = rng.normalVector(3);
    VecX x(18);
    x << rng.normalVector(3), rng.normalVector(3) * 2.0, rng.normalVector(3) * 3.0,
        rng.normalVector(3) * 10.0,
        Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.2, -0.1)),
        rng.normalVector(3) * 0.3;
    auto loss = [&](const VecX& y) {
      const EndEffectorState s = ee.evaluate(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6),
                                             y.segment<3>(9), y.segment<3>(12), y.segment<3>(15));
      return w_p.dot(s.p_W) + w_v.dot(s.v_W);
    };
    const EndEffectorGradient g =
        ee.gradient(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9),
                    x.segment<3>(12), x.segment<3>(15), w_p, w_v);
    VecX analytic(18);
    analytic << g.p_b, g.v_b, g.a_b, g.j_b, g.p_D, g.v_D;
    const VecX fd = test::numericGradient(loss, x);
    EXPECT_LE(test::relativeError(analytic, fd), test::kFdRelTol);
    // Each block on its own (a wrong small block must not hide behind a large one).
    for (int b = 0; b < 6; ++b)
      EXPECT_LE(test::relativeError(analytic.segment<3>(3 * b), fd.segment<3>(3 * b), 1e-6),
                test::kFdRelTol)
          << "block " << b;
  }
}

}  // namespace
}  // namespace talon::robot
