#include "talon/robot/flatness.h"

#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "talon/core/rng.h"

namespace talon::robot {
namespace {

constexpr double kMass = 1.8;
constexpr double kG = 9.81;

Vec3 vee(const Mat3& m) {
  return Vec3(m(2, 1), m(0, 2), m(1, 0));
}

TEST(Flatness, HoverGivesWeightAndIdentity) {
  const FlatnessMap map(kMass, kG);
  const FlatState s = map.forward(Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(s.thrust_n, kMass * kG, 1e-12);
  EXPECT_NEAR(s.thrust_acc_m_s2, kG, 1e-12);
  EXPECT_LE((s.R_WB - Mat3::Identity()).norm(), 1e-15);
  EXPECT_LE(s.omega_B_rad_s.norm(), 1e-15);
}

TEST(Flatness, ConstantHorizontalAccelerationGivesAnalyticTilt) {
  const FlatnessMap map(kMass, kG);
  for (double ax : {-6.0, -1.0, 2.0, 5.0}) {
    const FlatState s = map.forward(Vec3(ax, 0, 0), Vec3::Zero());
    const double tilt = std::atan2(ax, kG);  // pitch about +y
    const Mat3 expected = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
    EXPECT_LE((s.R_WB - expected).norm(), 1e-12) << ax;
    EXPECT_NEAR(std::acos(s.z_B.z()), std::abs(tilt), 1e-12);
    EXPECT_NEAR(s.thrust_n, kMass * std::hypot(ax, kG), 1e-12);
  }
  // Along y the tilt is a roll about -x.
  const FlatState s = map.forward(Vec3(0, 3.0, 0), Vec3::Zero());
  const Mat3 expected = Eigen::AngleAxisd(-std::atan2(3.0, kG), Vec3::UnitX()).toRotationMatrix();
  EXPECT_LE((s.R_WB - expected).norm(), 1e-12);
}

TEST(Flatness, AttitudeIsARotationWithoutYaw) {
  const FlatnessMap map(kMass, kG);
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    const Vec3 a(rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-6, 8));
    const FlatState s = map.forward(a, Vec3::Zero());
    EXPECT_LE((s.R_WB.transpose() * s.R_WB - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(s.R_WB.determinant(), 1.0, 1e-12);
    EXPECT_LE((s.R_WB.col(2) - (a + kG * e3()).normalized()).norm(), 1e-12);
    // Minimal rotation: its axis is horizontal and its angle is the tilt.
    const Eigen::AngleAxisd aa(s.R_WB);
    EXPECT_NEAR(aa.angle(), std::acos(s.z_B.z()), 1e-9);
    if (aa.angle() > 1e-6) {
      EXPECT_NEAR(aa.axis().z(), 0.0, 1e-9);
    }
  }
}

TEST(Flatness, BodyRatesMatchTheAttitudeDerivative) {
  // a(t) along a smooth curve with j = a'(t); omega_B must equal vee(R^T dR/dt).
  const FlatnessMap map(kMass, kG);
  auto acc = [](double t) {
    return Vec3(3 * std::sin(1.3 * t), -2 * std::cos(0.7 * t), std::sin(t));
  };
  auto jerk = [](double t) {
    return Vec3(3 * 1.3 * std::cos(1.3 * t), 2 * 0.7 * std::sin(0.7 * t), std::cos(t));
  };
  for (double t : {0.0, 0.4, 1.1, 2.5}) {
    const double h = 1e-6;
    const Mat3 rp = map.forward(acc(t + h), jerk(t + h)).R_WB;
    const Mat3 rm = map.forward(acc(t - h), jerk(t - h)).R_WB;
    const FlatState s = map.forward(acc(t), jerk(t));
    const Vec3 omega_fd = vee(s.R_WB.transpose() * (rp - rm) / (2 * h));
    EXPECT_LE((s.omega_B_rad_s - omega_fd).norm(), 1e-7 * std::max(1.0, omega_fd.norm())) << t;
  }
}

TEST(Flatness, BackwardMatchesFiniteDifferences) {
  const FlatnessMap map(kMass, kG);
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    // A random linear functional of all outputs.
    FlatGradient w;
    w.thrust_acc = rng.normal();
    w.z_B = rng.normalVector(3);
    w.R_WB = Eigen::Map<const Mat3>(rng.normalVector(9).data());
    w.omega_B = rng.normalVector(3);
    auto loss = [&](const VecX& x) {
      const FlatState s = map.forward(x.head<3>(), x.tail<3>());
      return w.thrust_acc * s.thrust_acc_m_s2 + w.z_B.dot(s.z_B) +
             (w.R_WB.array() * s.R_WB.array()).sum() + w.omega_B.dot(s.omega_B_rad_s);
    };
    VecX x(6);
    x << rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(-5, 7), rng.uniform(-20, 20),
        rng.uniform(-20, 20), rng.uniform(-20, 20);
    const FlatState s = map.forward(x.head<3>(), x.tail<3>());
    Vec3 ga, gj;
    map.backward(s, w, &ga, &gj);
    VecX analytic(6);
    analytic << ga, gj;
    const VecX fd = test::numericGradient(loss, x);
    EXPECT_LE(test::relativeError(analytic, fd), test::kFdRelTol) << x.transpose();
  }
}

}  // namespace
}  // namespace talon::robot
