#include "talon/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace talon {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  bool any_difference = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    any_difference |= (x != c.uniform());
  }
  EXPECT_TRUE(any_difference);
}

TEST(Rng, StreamsDiffer) {
  Rng a = Rng::forStream(7, 0), b = Rng::forStream(7, 1), a2 = Rng::forStream(7, 0);
  EXPECT_NE(a.uniform(), b.uniform());
  a = Rng::forStream(7, 0);
  EXPECT_EQ(a.uniform(), a2.uniform());
}

TEST(Rng, MomentsMatchTheDistributions) {
  Rng rng(1);
  const int n = 200000;
  double sum_u = 0, sum_n = 0, sum_n2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double z = rng.normal();
    sum_n += z;
    sum_n2 += z * z;
  }
  // Standard errors: uniform mean 1/sqrt(12 n) ~ 6.5e-4; normal mean 1/sqrt(n) ~ 2.2e-3;
  // normal variance sqrt(2/n) ~ 3.2e-3. Bounds at ~5 standard errors.
  EXPECT_NEAR(sum_u / n, 0.5, 3.5e-3);
  EXPECT_NEAR(sum_n / n, 0.0, 1.2e-2);
  EXPECT_NEAR(sum_n2 / n, 1.0, 1.6e-2);
}

TEST(Rng, IndexIsUniform) {
  Rng rng(3);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i)
    ++counts[rng.index(5)];
  for (int c : counts)
    EXPECT_NEAR(c, 10000, 500);  // sd ~ 89
}

}  // namespace
}  // namespace talon
