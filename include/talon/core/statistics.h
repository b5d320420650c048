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

}  // namespace talon
