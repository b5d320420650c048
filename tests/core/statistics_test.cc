#include "talon/core/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace talon {
namespace {

TEST(Statistics, MeanIntervalOfAKnownSample) {
  // Mean 5, sample standard deviation sqrt(32 / 7) = 2.138; half width 1.96 s / sqrt(8).
  const MeanInterval m = meanInterval({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(m.n, 8);
  EXPECT_DOUBLE_EQ(m.mean, 5.0);
  const double half = 1.96 * std::sqrt(32.0 / 7.0) / std::sqrt(8.0);
  EXPECT_NEAR(m.ci95.lo, 5.0 - half, 1e-12);
  EXPECT_NEAR(m.ci95.hi, 5.0 + half, 1e-12);
  const MeanInterval one = meanInterval({3.5});
  EXPECT_EQ(one.ci95.lo, 3.5);
  EXPECT_EQ(one.ci95.hi, 3.5);
  EXPECT_TRUE(std::isnan(meanInterval({}).mean));
}

TEST(Statistics, WilsonIntervalOfKnownCases) {
  // 8 of 10: the textbook interval [0.4902, 0.9433].
  const Interval w = wilson(8, 10);
  EXPECT_NEAR(w.lo, 0.4902, 1e-4);
  EXPECT_NEAR(w.hi, 0.9433, 1e-4);
  EXPECT_EQ(wilson(0, 0).lo, 0.0);
  EXPECT_EQ(wilson(0, 0).hi, 1.0);
}

TEST(Statistics, PairedRateDifferenceOfAKnownCase) {
  // 100 paired trials, 20 won by b alone and 10 by a alone: d = 0.1, var = (30 - 1) / 1e4.
  const MeanInterval d = pairedRateDifference(20, 10, 100);
  EXPECT_DOUBLE_EQ(d.mean, 0.1);
  EXPECT_NEAR(d.ci95.hi - d.mean, 1.96 * std::sqrt(29.0) / 100.0, 1e-12);
  EXPECT_NEAR(d.mean - d.ci95.lo, 1.96 * std::sqrt(29.0) / 100.0, 1e-12);
  // The same as the mean of the per-trial differences (+1, -1, 0) with the population variance.
  std::vector<double> per_trial(100, 0.0);
  for (int i = 0; i < 30; ++i)
    per_trial[i] = i < 20 ? 1.0 : -1.0;
  const MeanInterval m = meanInterval(per_trial);
  EXPECT_NEAR(m.mean, d.mean, 1e-12);
  EXPECT_NEAR((m.ci95.hi - m.mean) * std::sqrt(99.0 / 100.0), d.ci95.hi - d.mean, 1e-12);
  // No discordant trial: a zero-width interval at 0; no trials: NaN.
  const MeanInterval none = pairedRateDifference(0, 0, 50);
  EXPECT_EQ(none.ci95.lo, 0.0);
  EXPECT_EQ(none.ci95.hi, 0.0);
  EXPECT_TRUE(std::isnan(pairedRateDifference(0, 0, 0).mean));
}

}  // namespace
}  // namespace talon
