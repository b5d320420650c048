/// @file
/// Small statistics helpers for reports: quantiles and binomial confidence intervals.
#pragma once

#include <vector>

namespace talon {

/// The @p q quantile (0..1) of @p values, linearly interpolated between order statistics; NaN
/// for no values.
double percentile(std::vector<double> values, double q);

/// A two-sided 95 % Wilson score interval of a binomial proportion.
struct Interval {
  double lo = 0.0;  ///< lower bound
  double hi = 0.0;  ///< upper bound
};
/// Wilson interval of @p successes out of @p trials (z = 1.96); [0, 1] for no trials.
Interval wilson(int successes, int trials);

/// A mean with its two-sided 95 % interval, mean +- 1.96 s / sqrt(n) (s the sample standard
/// deviation; the normal approximation, for the hundreds of scenes of a study).
struct MeanInterval {
  double mean = 0.0;
  Interval ci95;
  int n = 0;
};
/// The mean of @p values and its interval; NaN for no values, a zero-width interval for one.
MeanInterval meanInterval(const std::vector<double>& values);

/// The difference of two success rates measured on the same @p n trials, b minus a, from the
/// discordant trials (@p only_b succeeded under b alone, @p only_a under a alone): mean
/// (only_b - only_a) / n with the adjusted Wald interval for paired proportions of Agresti and
/// Min (2005): the Wald interval after adding 1/2 to each of the four cells (never of zero
/// width), clipped to [-1, 1]. NaN for no trials.
MeanInterval pairedRateDifference(int only_b, int only_a, int n);

}  // namespace talon
