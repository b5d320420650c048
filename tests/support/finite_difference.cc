#include "finite_difference.h"

#include <algorithm>
#include <limits>

namespace talon::test {

VecX numericGradient(const std::function<double(const VecX&)>& f, const VecX& x, double h) {
  VecX g(x.size());
  VecX xp = x, xm = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    xp[i] = x[i] + h;
    xm[i] = x[i] - h;
    g[i] = (f(xp) - f(xm)) / (2.0 * h);
    xp[i] = xm[i] = x[i];
  }
  return g;
}

MatX numericJacobian(const std::function<VecX(const VecX&)>& f, const VecX& x, double h) {
  const VecX f0 = f(x);
  MatX jac(f0.size(), x.size());
  VecX xp = x, xm = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    xp[i] = x[i] + h;
    xm[i] = x[i] - h;
    jac.col(i) = (f(xp) - f(xm)) / (2.0 * h);
    xp[i] = xm[i] = x[i];
  }
  return jac;
}

double relativeError(const MatX& a, const MatX& b, double floor) {
  const double scale = std::max({a.norm(), b.norm(), floor});
  return (a - b).norm() / scale;
}

double bestRelativeError(const std::function<double(const VecX&)>& f, const VecX& x,
                         const VecX& grad) {
  double best = std::numeric_limits<double>::infinity();
  for (double h = 1e-4; h >= 1e-8; h *= 0.1)
    best = std::min(best, relativeError(grad, numericGradient(f, x, h)));
  return best;
}

}  // namespace talon::test
