#include "talon/learn/normalization.h"

#include <cmath>

#include <fmt/format.h>

#include "talon/core/error.h"

namespace talon::learn {

namespace {
void meanStd(const MatX& x, VecX* mean, VecX* stddev) {
  *mean = x.colwise().mean().transpose();
  *stddev = ((x.rowwise() - mean->transpose()).array().square().colwise().sum() /
             std::max<Eigen::Index>(1, x.rows() - 1))
                .sqrt()
                .matrix()
                .transpose();
  *stddev = stddev->cwiseMax(kNormMinSpread);
}
}  // namespace

Normalization Normalization::fit(const MatX& conditions, const MatX& z, int waypoint_entries) {
  TALON_DEMAND(conditions.rows() == z.rows() && conditions.rows() >= 2,
               "normalization needs >= 2 rows");
  Normalization n;
  n.waypoint_entries = waypoint_entries;
  meanStd(conditions, &n.c_mean, &n.c_std);
  MatX u = z;
  TALON_DEMAND((z.rightCols(z.cols() - waypoint_entries).array() > 0.0).all(),
               "durations must be positive");
  u.rightCols(z.cols() - waypoint_entries) =
      z.rightCols(z.cols() - waypoint_entries).array().log().matrix();
  meanStd(u, &n.u_mean, &n.u_std);
  return n;
}

VecX Normalization::normalizeZ(const VecX& z) const {
  VecX u = z;
  for (Eigen::Index i = waypoint_entries; i < z.size(); ++i)
    u[i] = std::log(z[i]);
  return (u - u_mean).cwiseQuotient(u_std);
}

VecX Normalization::denormalizeZ(const VecX& u_hat) const {
  VecX z = u_hat.cwiseProduct(u_std) + u_mean;
  for (Eigen::Index i = waypoint_entries; i < z.size(); ++i)
    z[i] = std::exp(z[i]);
  return z;
}

VecX Normalization::normalizeC(const VecX& c) const {
  return (c - c_mean).cwiseQuotient(c_std);
}

VecX Normalization::denormalizeJacobian(const VecX& u_hat) const {
  VecX j = u_std;
  const VecX z = denormalizeZ(u_hat);
  for (Eigen::Index i = waypoint_entries; i < j.size(); ++i)
    j[i] = u_std[i] * z[i];
  return j;
}

void Normalization::validate(const std::string& what) const {
  auto check = [&](const VecX& v, const char* name, double lo, double hi) {
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || v[i] < lo || v[i] > hi)
        throw InputError(fmt::format(
            "{}: normalization {} entry {} is {:.6g}, outside [{:g}, {:g}] (no trajectory data)",
            what, name, i, v[i], lo, hi));
  };
  check(c_mean, "c_mean", -kNormMaxMean, kNormMaxMean);
  check(u_mean, "u_mean", -kNormMaxMean, kNormMaxMean);
  check(c_std, "c_std", kNormMinSpread, kNormMaxSpread);
  check(u_std, "u_std", kNormMinSpread, kNormMaxSpread);
}

}  // namespace talon::learn
