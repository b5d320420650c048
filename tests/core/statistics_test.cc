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
  // 100 paired trials, 20 won by b alone and 10 by a alone: d = 0.1; the adjusted cells
  // 20.5 and 10.5 of 102 give d' = 10 / 102 and var = (31 / 102 - d'^2) / 102.
  const MeanInterval d = pairedRateDifference(20, 10, 100);
  EXPECT_DOUBLE_EQ(d.mean, 0.1);
  const double dp = 10.0 / 102.0;
  const double half = 1.96 * std::sqrt((31.0 / 102.0 - dp * dp) / 102.0);
  EXPECT_NEAR(d.ci95.lo, dp - half, 1e-12);
  EXPECT_NEAR(d.ci95.hi, dp + half, 1e-12);
  // Close to the plain Wald interval of the per-trial differences at this size.
  std::vector<double> per_trial(100, 0.0);
  for (int i = 0; i < 30; ++i)
    per_trial[i] = i < 20 ? 1.0 : -1.0;
  const MeanInterval m = meanInterval(per_trial);
  EXPECT_NEAR(m.ci95.lo, d.ci95.lo, 0.01);
  EXPECT_NEAR(m.ci95.hi, d.ci95.hi, 0.01);
  // Never of zero width: no discordant trial, or every trial won by b alone (one scene).
  const MeanInterval none = pairedRateDifference(0, 0, 50);
  EXPECT_LT(none.ci95.lo, 0.0);
  EXPECT_GT(none.ci95.hi, 0.0);
  const MeanInterval one = pairedRateDifference(1, 0, 1);
  EXPECT_DOUBLE_EQ(one.mean, 1.0);
  EXPECT_LT(one.ci95.lo, 0.0);  // one scene does not show an ordering
  EXPECT_LE(one.ci95.hi, 1.0);
  EXPECT_TRUE(std::isnan(pairedRateDifference(0, 0, 0).mean));
}

}  // namespace
}  // namespace talon
