#include "talon/traj/duration_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace talon::traj {
namespace {

TEST(DurationMap, RoundTripAndPositivity) {
  const DurationMap map(0.8);
  for (double tau = -20.0; tau <= 20.0; tau += 0.37) {
    const double t = map.toDuration(tau);
    EXPECT_GT(t, 0.0);
    EXPECT_NEAR(map.toTau(t), tau, 1e-9 * std::max(1.0, std::abs(tau)));
  }
  EXPECT_DOUBLE_EQ(map.toDuration(0.0), 0.8);
}

TEST(DurationMap, DerivativeMatchesFiniteDifferencesAndIsPositive) {
  const DurationMap map(1.3);
  for (double tau : {-5.0, -1.0, -0.2, -1e-3, 1e-3, 0.2, 1.0, 5.0}) {
    const double h = 1e-6;
    const double fd = (map.toDuration(tau + h) - map.toDuration(tau - h)) / (2 * h);
    EXPECT_NEAR(map.derivative(tau), fd, 1e-7 * std::max(1.0, std::abs(fd)));
    EXPECT_GT(map.derivative(tau), 0.0);
  }
}

TEST(DurationMap, IsTwiceDifferentiableAtZero) {
  const DurationMap map(1.0);
  const double h = 1e-4;
  // One-sided second differences on each side agree with the value 1 * scale.
  const double left =
      (map.toDuration(0.0) - 2 * map.toDuration(-h) + map.toDuration(-2 * h)) / (h * h);
  const double right =
      (map.toDuration(2 * h) - 2 * map.toDuration(h) + map.toDuration(0.0)) / (h * h);
  EXPECT_NEAR(left, 1.0, 1e-3);
  EXPECT_NEAR(right, 1.0, 1e-3);
  EXPECT_NEAR(map.derivative(-1e-12), map.derivative(1e-12), 1e-9);
}

}  // namespace
}  // namespace talon::traj
