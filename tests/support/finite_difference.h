/// @file
/// Central finite differences for gradient tests.
///
/// Tolerance: the central difference with step h has truncation error ~ h^2 |f'''| / 6 and
/// round-off error ~ eps |f| / h. With h = 1e-5 (in the input's natural units) both are
/// <= 1e-9 relative for the smooth, O(1)-scaled functions tested here, so a relative error
/// bound of 1e-6 leaves three orders of margin while still catching any wrong term.
#pragma once

#include <functional>

#include "talon/core/types.h"

namespace talon::test {

/// Step for central differences.
constexpr double kFdStep = 1e-5;
/// Required relative agreement between an analytic gradient and its central difference.
constexpr double kFdRelTol = 1e-6;

/// Central-difference gradient of a scalar function.
VecX numericGradient(const std::function<double(const VecX&)>& f, const VecX& x,
                     double h = kFdStep);

/// Central-difference Jacobian (rows = outputs) of a vector function.
MatX numericJacobian(const std::function<VecX(const VecX&)>& f, const VecX& x, double h = kFdStep);

/// ||a - b|| / max(||a||, ||b||, floor): relative error with an absolute floor for near-zero
/// gradients.
double relativeError(const MatX& a, const MatX& b, double floor = 1e-8);

/// Smallest relative error between @p grad and central differences over the steps
/// 1e-4 .. 1e-8 (by decades). For strongly curved functions (penalties near the arm's
/// singularity, where rates blow up) the truncation error of a fixed step can exceed the
/// tolerance; a correct gradient matches at some step, a wrong one at none.
double bestRelativeError(const std::function<double(const VecX&)>& f, const VecX& x,
                         const VecX& grad);

}  // namespace talon::test
