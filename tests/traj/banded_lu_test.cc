#include "talon/traj/banded_lu.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "talon/core/rng.h"

namespace talon::traj {
namespace {

TEST(BandedLu, SolvesAgainstDenseReference) {
  Rng rng(9);
  const int n = 30, lower = 4, upper = 3;
  MatX dense = MatX::Zero(n, n);
  BandedLu lu;
  lu.reset(n, lower, upper);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lower); j <= std::min(n - 1, i + upper); ++j) {
      const double v = (i == j) ? 10.0 + rng.uniform() : rng.uniform(-1, 1);
      dense(i, j) = v;
      lu(i, j) = v;
    }
  ASSERT_TRUE(lu.factorize());
  MatX6 b(n, 6);
  for (int i = 0; i < n; ++i)
    b.row(i) = rng.normalVector(6).transpose();
  MatX6 x = b, xt = b;
  lu.solve(x);
  lu.solveTransposed(xt);
  const MatX x_ref = dense.partialPivLu().solve(MatX(b));
  const MatX xt_ref = dense.transpose().partialPivLu().solve(MatX(b));
  EXPECT_LE((MatX(x) - x_ref).norm() / x_ref.norm(), 1e-13);
  EXPECT_LE((MatX(xt) - xt_ref).norm() / xt_ref.norm(), 1e-13);
}

TEST(BandedLu, ReportsAZeroPivot) {
  BandedLu lu;
  lu.reset(3, 1, 1);
  lu(0, 1) = 1.0;
  lu(1, 0) = 1.0;
  lu(2, 2) = 1.0;
  EXPECT_FALSE(lu.factorize());
}

}  // namespace
}  // namespace talon::traj
