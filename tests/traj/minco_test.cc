#include "talon/traj/minco.h"

#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"

namespace talon::traj {
namespace {

struct Problem {
  Mat63 head, tail;
  Mat6X waypoints;
  VecX durations;
};

Problem randomProblem(int pieces, Rng& rng) {
  Problem p;
  for (int c = 0; c < 3; ++c) {
    p.head.col(c) = rng.normalVector(6) * (c == 0 ? 1.0 : 0.5);
    p.tail.col(c) = rng.normalVector(6) * (c == 0 ? 1.0 : 0.5);
  }
  p.waypoints.resize(6, pieces - 1);
  for (int i = 0; i + 1 < pieces; ++i)
    p.waypoints.col(i) = rng.normalVector(6);
  p.durations.resize(pieces);
  for (int i = 0; i < pieces; ++i)
    p.durations[i] = rng.uniform(0.3, 1.5);
  return p;
}

MincoS3 build(const Problem& p) {
  MincoS3 minco;
  minco.reset(p.head, p.tail, static_cast<int>(p.durations.size()));
  minco.generate(p.waypoints, p.durations);
  return minco;
}

class MincoPieces : public ::testing::TestWithParam<int> {};

TEST_P(MincoPieces, InterpolatesIsC4AndMeetsBoundaries) {
  Rng rng(100 + GetParam());
  const Problem p = randomProblem(GetParam(), rng);
  const MincoS3 minco = build(p);
  const int m = minco.pieces();
  for (int d = 0; d < 3; ++d) {
    EXPECT_LE((minco.pieceDerivative(0, 0.0, d) - p.head.col(d)).norm(), 1e-9) << d;
    EXPECT_LE((minco.pieceDerivative(m - 1, p.durations[m - 1], d) - p.tail.col(d)).norm(), 1e-9)
        << d;
  }
  for (int i = 0; i + 1 < m; ++i) {
    EXPECT_LE((minco.pieceDerivative(i, p.durations[i], 0) - p.waypoints.col(i)).norm(), 1e-9);
    for (int d = 0; d <= 4; ++d) {
      const Vec6 left = minco.pieceDerivative(i, p.durations[i], d);
      const Vec6 right = minco.pieceDerivative(i + 1, 0.0, d);
      EXPECT_LE((left - right).norm(), 1e-9 * std::max(1.0, left.norm()))
          << "junction " << i << " order " << d;
    }
  }
  // Global-time evaluation agrees with the piecewise one at a junction.
  const double t1 = p.durations[0];
  EXPECT_LE((minco.position(t1) - minco.pieceDerivative(0, t1, 0)).norm(), 1e-12);
}

TEST_P(MincoPieces, EnergyEqualsQuadrature) {
  Rng rng(200 + GetParam());
  const MincoS3 minco = build(randomProblem(GetParam(), rng));
  // 5-point Gauss-Legendre per piece on 8 sub-intervals (exact for the degree-4 integrand).
  const double nodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                           0.9061798459386640};
  const double weights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                             0.4786286704993665, 0.2369268850561891};
  double quad = 0.0;
  for (int i = 0; i < minco.pieces(); ++i) {
    const double t = minco.durations()[i];
    const int sub = 8;
    for (int s = 0; s < sub; ++s) {
      const double a = t * s / sub, b = t * (s + 1) / sub;
      for (int q = 0; q < 5; ++q) {
        const double tq = 0.5 * (a + b) + 0.5 * (b - a) * nodes[q];
        quad += 0.5 * (b - a) * weights[q] * minco.pieceDerivative(i, tq, 3).squaredNorm();
      }
    }
  }
  EXPECT_NEAR(minco.energy(), quad, 1e-8 * quad);
}

TEST_P(MincoPieces, GradientsMatchFiniteDifferences) {
  // K = energy + sum over sampled points of a smooth function of p and v, with sample times at
  // fixed fractions of each duration (as the optimizer's penalties), so K depends on T both
  // through the coefficients and explicitly.
  Rng rng(300 + GetParam());
  const Problem base = randomProblem(GetParam(), rng);
  const int m = static_cast<int>(base.durations.size());
  const Vec6 w = rng.normalVector(6);
  const int samples = 8;
  auto sampled = [&](const MincoS3& minco, MatX6* grad_c, VecX* grad_T) {
    double k = 0.0;
    for (int i = 0; i < m; ++i)
      for (int n = 0; n <= samples; ++n) {
        const double frac = static_cast<double>(n) / samples;
        const double t = frac * minco.durations()[i];
        const Vec6 pos = minco.pieceDerivative(i, t, 0);
        const Vec6 vel = minco.pieceDerivative(i, t, 1);
        // phi = sum_d sin(w_d p_d) + 0.1 ||v||^2
        Vec6 dphi_dp, dphi_dv = 0.2 * vel;
        for (int d = 0; d < 6; ++d) {
          k += std::sin(w[d] * pos[d]);
          dphi_dp[d] = w[d] * std::cos(w[d] * pos[d]);
        }
        k += 0.1 * vel.squaredNorm();
        if (grad_c != nullptr) {
          for (int c = 0; c < 6; ++c) {
            grad_c->row(6 * i + c) += monomialDerivative(c, 0, t) * dphi_dp.transpose() +
                                      monomialDerivative(c, 1, t) * dphi_dv.transpose();
          }
          const Vec6 acc = minco.pieceDerivative(i, t, 2);
          (*grad_T)[i] += frac * (dphi_dp.dot(vel) + dphi_dv.dot(acc));
        }
      }
    return k;
  };
  auto total = [&](const VecX& x) {
    Problem p = base;
    p.waypoints = Eigen::Map<const Mat6X>(x.data(), 6, m - 1);
    p.durations = x.tail(m);
    const MincoS3 minco = build(p);
    return minco.energy() + sampled(minco, nullptr, nullptr);
  };
  VecX x(6 * (m - 1) + m);
  x << Eigen::Map<const VecX>(base.waypoints.data(), 6 * (m - 1)), base.durations;

  MincoS3 minco = build(base);
  MatX6 grad_c = MatX6::Zero(6 * m, 6);
  VecX grad_T = VecX::Zero(m);
  minco.addEnergyGradient(&grad_c, &grad_T);
  sampled(minco, &grad_c, &grad_T);
  Mat6X grad_q;
  VecX grad_dur;
  minco.propagateGradient(grad_c, grad_T, &grad_q, &grad_dur);
  VecX analytic(x.size());
  analytic << Eigen::Map<const VecX>(grad_q.data(), 6 * (m - 1)), grad_dur;
  const VecX fd = test::numericGradient(total, x);
  EXPECT_LE(test::relativeError(analytic, fd), test::kFdRelTol);
  EXPECT_LE(test::relativeError(analytic.tail(m), fd.tail(m)), test::kFdRelTol);
}

INSTANTIATE_TEST_SUITE_P(Pieces, MincoPieces, ::testing::Values(1, 2, 3, 6, 10));

TEST(Minco, SingleRestToRestPieceIsTheMinimumJerkPolynomial) {
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  Vec6 p0, pf;
  p0 << 0.1, -0.2, 0.3, 0.0, 0.0, -0.1;
  pf << 2.0, 1.0, -0.5, 0.02, -0.03, -0.2;
  head.col(0) = p0;
  tail.col(0) = pf;
  const double duration = 1.7;
  MincoS3 minco;
  minco.reset(head, tail, 1);
  VecX t(1);
  t << duration;
  minco.generate(Mat6X(6, 0), t);
  for (int k = 0; k <= 20; ++k) {
    const double tk = duration * k / 20.0;
    const double s = tk / duration;
    const Vec6 expected =
        p0 + (pf - p0) * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
    EXPECT_LE((minco.position(tk) - expected).norm(), 1e-12);
  }
  // Its energy: 720 ||pf - p0||^2 / T^5.
  EXPECT_NEAR(minco.energy(), 720.0 * (pf - p0).squaredNorm() / std::pow(duration, 5), 1e-9);
}

TEST(Minco, ItIsTheMinimumOfTheJerkEnergy) {
  // Insert an extra waypoint at a piece's midpoint: through the MINCO point the trajectory and
  // its energy are unchanged; anywhere else the energy can only rise.
  Rng rng(4);
  Problem p = randomProblem(3, rng);
  const MincoS3 minco = build(p);
  Problem split = p;
  split.waypoints.resize(6, 3);
  split.waypoints << p.waypoints.col(0), minco.pieceDerivative(1, 0.5 * p.durations[1], 0),
      p.waypoints.col(1);
  split.durations.resize(4);
  split.durations << p.durations[0], 0.5 * p.durations[1], 0.5 * p.durations[1], p.durations[2];
  const MincoS3 fine = build(split);
  EXPECT_NEAR(fine.energy(), minco.energy(), 1e-9 * minco.energy());
  for (int trial = 0; trial < 10; ++trial) {
    Problem moved = split;
    moved.waypoints.col(1) += 0.05 * rng.normalVector(6);
    EXPECT_GT(build(moved).energy(), minco.energy());
  }
}

TEST(Minco, RejectsBadInput) {
  MincoS3 minco;
  EXPECT_THROW(minco.reset(Mat63::Zero(), Mat63::Zero(), 0), InputError);
  minco.reset(Mat63::Zero(), Mat63::Zero(), 2);
  VecX bad(2);
  bad << 1.0, -1.0;
  EXPECT_THROW(minco.generate(Mat6X::Zero(6, 1), bad), InputError);
  bad << 1.0, NAN;
  EXPECT_THROW(minco.generate(Mat6X::Zero(6, 1), bad), InputError);
  EXPECT_THROW(minco.generate(Mat6X::Zero(6, 2), VecX::Ones(2)), InputError);
}

}  // namespace
}  // namespace talon::traj
