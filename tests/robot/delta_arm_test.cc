#include "talon/robot/delta_arm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "talon/core/rng.h"

namespace talon::robot {
namespace {

// The closed-form checks are of the arm's own geometry: the end plate's centre (tool offset 0).
DeltaArmParams plateParams() {
  DeltaArmParams p;
  p.tool_z_m = 0.0;
  return p;
}

class DeltaArmTest : public ::testing::Test {
 protected:
  DeltaArmParams params = plateParams();
  DeltaArm arm{params};

  /// A random point of the workspace: FK of random joints within the limits (kept away from
  /// the limits and the singular boundary by 0.05 rad).
  Vec3 sampleWorkspacePoint(Rng& rng) {
    for (;;) {
      const Vec3 joints(rng.uniform(params.joint_min_rad + 0.05, params.joint_max_rad - 0.05),
                        rng.uniform(params.joint_min_rad + 0.05, params.joint_max_rad - 0.05),
                        rng.uniform(params.joint_min_rad + 0.05, params.joint_max_rad - 0.05));
      const DeltaFkResult fk = arm.forward(joints);
      if (fk.reachable && arm.margins(fk.p_D_m).head<3>().maxCoeff() < -0.02) return fk.p_D_m;
    }
  }
};

TEST_F(DeltaArmTest, HorizontalArmsMatchClosedForm) {
  // theta = 0: elbows at radius R_b + L_a in the base plane; the plate hangs at
  // z = -sqrt(L_f^2 - (R_b + L_a - r_e)^2).
  const DeltaFkResult fk = arm.forward(Vec3::Zero());
  ASSERT_TRUE(fk.reachable);
  const double horizontal = params.base_radius_m + params.upper_arm_m - params.effector_radius_m;
  const double z = -std::sqrt(params.forearm_m * params.forearm_m - horizontal * horizontal);
  EXPECT_NEAR(fk.p_D_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(fk.p_D_m.y(), 0.0, 1e-12);
  EXPECT_NEAR(fk.p_D_m.z(), z, 1e-12);
  const DeltaIkResult ik = arm.inverse(fk.p_D_m);
  EXPECT_TRUE(ik.feasible());
  EXPECT_NEAR(ik.joints_rad.norm(), 0.0, 1e-9);
}

TEST_F(DeltaArmTest, SymmetricPointsGiveEqualJointsAndDownIsPositive) {
  const DeltaIkResult home = arm.inverse(params.home_D_m);
  const DeltaIkResult low = arm.inverse(Vec3(0, 0, params.grasp_extension_m));
  ASSERT_TRUE(home.feasible());
  ASSERT_TRUE(low.feasible());
  EXPECT_NEAR(home.joints_rad[0], home.joints_rad[1], 1e-12);
  EXPECT_NEAR(home.joints_rad[0], home.joints_rad[2], 1e-12);
  EXPECT_GT(low.joints_rad[0], home.joints_rad[0]);  // lower point = arms rotated further down
  // Moving toward arm 0 (+x) needs less reach from arm 0: it rotates up (smaller angle).
  const DeltaIkResult toward0 = arm.inverse(params.home_D_m + Vec3(0.02, 0, 0));
  EXPECT_LT(toward0.joints_rad[0], home.joints_rad[0]);
}

TEST_F(DeltaArmTest, ForwardOfInverseIsIdentityOverTheWorkspace) {
  Rng rng(2024);
  double worst = 0.0;
  const int samples = 2000;
  for (int s = 0; s < samples; ++s) {
    const Vec3 p = sampleWorkspacePoint(rng);
    const DeltaIkResult ik = arm.inverse(p);
    ASSERT_TRUE(ik.reachable) << p.transpose();
    const DeltaFkResult fk = arm.forward(ik.joints_rad);
    ASSERT_TRUE(fk.reachable);
    worst = std::max(worst, (fk.p_D_m - p).norm());
  }
  EXPECT_LE(worst, 1e-9);
}

TEST_F(DeltaArmTest, InverseOfForwardIsIdentity) {
  Rng rng(5);
  for (int s = 0; s < 500; ++s) {
    const Vec3 joints(rng.uniform(-0.5, 1.4), rng.uniform(-0.5, 1.4), rng.uniform(-0.5, 1.4));
    const DeltaFkResult fk = arm.forward(joints);
    if (!fk.reachable || arm.margins(fk.p_D_m).head<3>().maxCoeff() > -1e-3) continue;
    const DeltaIkResult ik = arm.inverse(fk.p_D_m);
    ASSERT_TRUE(ik.reachable);
    EXPECT_LE((ik.joints_rad - joints).norm(), 1e-9) << joints.transpose();
  }
}

TEST_F(DeltaArmTest, OutsideTheWorkspaceIsInfeasible) {
  const Vec3 outside[] = {Vec3(0, 0, -0.40), Vec3(0.30, 0, -0.10), Vec3(0, 0.25, -0.15),
                          Vec3(0, 0, -0.01)};
  for (const Vec3& p : outside) {
    const DeltaIkResult ik = arm.inverse(p);
    EXPECT_FALSE(ik.feasible()) << p.transpose();
    EXPECT_GT(arm.feasibilityMargin(p), 0.0) << p.transpose();
  }
  // Reachable but beyond the upper joint limit: a point far below with arms nearly vertical.
  DeltaArmParams tight = params;
  tight.joint_max_rad = deg2rad(40.0);
  const DeltaArm tight_arm(tight);
  const DeltaIkResult ik = tight_arm.inverse(Vec3(0, 0, params.grasp_extension_m));
  EXPECT_TRUE(ik.reachable);
  EXPECT_FALSE(ik.within_limits);
  EXPECT_FALSE(arm.inverse(Vec3(NAN, 0, -0.1)).feasible());
  EXPECT_FALSE(arm.forward(Vec3(0, NAN, 0)).reachable);
  EXPECT_FALSE(arm.forward(Vec3(-1.5, -1.5, -1.5)).within_limits);
  EXPECT_FALSE(arm.forward(Vec3(3.0, 3.0, 3.0)).feasible());
}

TEST_F(DeltaArmTest, JointJacobianMatchesFiniteDifferences) {
  Rng rng(11);
  for (int s = 0; s < 50; ++s) {
    const Vec3 p = sampleWorkspacePoint(rng);
    const Mat3 jac = arm.jointJacobian(p, arm.inverse(p).joints_rad);
    const MatX fd = test::numericJacobian(
        [&](const VecX& x) -> VecX { return arm.inverse(Vec3(x)).joints_rad; }, p, 1e-6);
    EXPECT_LE(test::relativeError(jac, fd), test::kFdRelTol) << p.transpose();
  }
}

TEST_F(DeltaArmTest, JointRatesMatchFiniteDifferences) {
  Rng rng(14);
  for (int s = 0; s < 50; ++s) {
    const Vec3 p = sampleWorkspacePoint(rng);
    // Away from the parallel singularity (forearm normal to the elbow's motion), where the rates
    // and their derivatives blow up and finite differences lose their accuracy.
    if (arm.jointJacobian(p, arm.inverse(p).joints_rad).norm() > 40.0) continue;
    const Vec3 v = rng.normalVector(3) * 0.5;
    auto rates = [&](const VecX& x) -> VecX {
      const Vec3 q = x.head<3>();
      return arm.jointRates(q, x.tail<3>(), arm.inverse(q).joints_rad);
    };
    Mat3 d_dp, d_dv;
    const Vec3 r = arm.jointRates(p, v, arm.inverse(p).joints_rad, &d_dp, &d_dv);
    // thetadot is the time derivative of theta along p + v t.
    const double h = 1e-6;
    const Vec3 fd_rate =
        (arm.inverse(p + h * v).joints_rad - arm.inverse(p - h * v).joints_rad) / (2 * h);
    EXPECT_LE((r - fd_rate).norm(), 1e-7 * std::max(1.0, r.norm()));
    VecX x(6);
    x << p, v;
    const MatX fd = test::numericJacobian(rates, x, 1e-6);
    EXPECT_LE(test::relativeError(d_dp, fd.leftCols(3)), test::kFdRelTol);
    EXPECT_LE(test::relativeError(d_dv, fd.rightCols(3)), test::kFdRelTol);
  }
}

TEST_F(DeltaArmTest, AnalyzeAgreesWithTheSeparateFunctions) {
  Rng rng(15);
  for (int s = 0; s < 100; ++s) {
    const Vec3 p = sampleWorkspacePoint(rng) + 0.02 * rng.normalVector(3);
    const Vec3 v = rng.normalVector(3);
    ArmSample a;
    arm.analyze(p, v, &a);
    const DeltaIkResult ik = arm.inverse(p);
    if (!ik.reachable) continue;
    DeltaMarginJacobian jac;
    EXPECT_LE((a.margins - arm.margins(p, &jac)).norm(), 1e-12);
    EXPECT_LE((a.joints_rad - ik.joints_rad).norm(), 1e-12);
    Mat3 d_dp, d_dv;
    EXPECT_LE((a.rates_rad_s - arm.jointRates(p, v, ik.joints_rad, &d_dp, &d_dv)).norm(), 1e-9);
    for (int k = 0; k < 9; ++k)
      EXPECT_LE((arm.marginGradient(a, k) - jac.row(k).transpose()).norm(),
                1e-9 * (1 + jac.row(k).norm()));
    for (int i = 0; i < 3; ++i) {
      Vec3 gp, gv;
      arm.rateGradient(a, i, &gp, &gv);
      EXPECT_LE((gp - d_dp.row(i).transpose()).norm(), 1e-9 * (1 + gp.norm()));
      EXPECT_LE((gv - d_dv.row(i).transpose()).norm(), 1e-9 * (1 + gv.norm()));
    }
  }
}

TEST_F(DeltaArmTest, MarginGradientsMatchFiniteDifferences) {
  Rng rng(12);
  for (int s = 0; s < 50; ++s) {
    // Points in and somewhat beyond the workspace (margins active and inactive).
    const Vec3 p =
        sampleWorkspacePoint(rng) +
        Vec3(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03));
    if (!arm.inverse(p).reachable) continue;
    DeltaMarginJacobian jac;
    arm.margins(p, &jac);
    const MatX fd =
        test::numericJacobian([&](const VecX& x) -> VecX { return arm.margins(Vec3(x)); }, p, 1e-6);
    EXPECT_LE(test::relativeError(jac, fd), test::kFdRelTol) << p.transpose();

    Vec3 grad;
    arm.feasibilityMargin(p, &grad);
    const VecX fd_scalar = test::numericGradient(
        [&](const VecX& x) { return arm.feasibilityMargin(Vec3(x)); }, p, 1e-6);
    EXPECT_LE(test::relativeError(grad, fd_scalar), test::kFdRelTol) << p.transpose();
  }
}

TEST_F(DeltaArmTest, FeasibilityMarginSignsAgreeWithIk) {
  Rng rng(13);
  int agree = 0, total = 0;
  for (int s = 0; s < 2000; ++s) {
    const Vec3 p(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(-0.30, -0.02));
    const DeltaMargins g = arm.margins(p);
    const bool margins_ok = (g.array() < 0.0).all();
    ++total;
    agree += (margins_ok == arm.inverse(p).feasible());
  }
  EXPECT_EQ(agree, total);
}

}  // namespace
}  // namespace talon::robot

namespace talon::robot {
namespace {

// With a tool offset the arm's point is the grasp point: a pure translation of the plate.
TEST(DeltaArmTool, GraspPointIsThePlateTranslatedByTheToolOffset) {
  const DeltaArm plate(plateParams());
  const DeltaArm tool(DeltaArmParams{});
  const Vec3 t = tool.tool();
  ASSERT_LT(t.z(), 0.0);
  Rng rng(4);
  for (int k = 0; k < 200; ++k) {
    const Vec3 joints(rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
    const DeltaFkResult a = plate.forward(joints), b = tool.forward(joints);
    ASSERT_TRUE(a.reachable && b.reachable);
    EXPECT_LE((b.p_D_m - (a.p_D_m + t)).norm(), 1e-15);
    EXPECT_LE((tool.inverse(b.p_D_m).joints_rad - joints).norm(), 1e-9);
    const Vec3 v(0.1, -0.2, 0.3);
    EXPECT_LE((tool.jointRates(b.p_D_m, v, joints) - plate.jointRates(a.p_D_m, v, joints)).norm(),
              1e-12);
    EXPECT_NEAR(tool.feasibilityMargin(b.p_D_m), plate.feasibilityMargin(a.p_D_m), 1e-12);
  }
}

}  // namespace
}  // namespace talon::robot
