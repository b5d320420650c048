#include "talon/traj/minco.h"

#include <fmt/format.h>

#include <cmath>

#include "talon/core/error.h"

namespace talon::traj {

double monomialDerivative(int k, int order, double t) {
  if (order > k) return 0.0;
  double factor = 1.0;
  for (int m = k; m > k - order; --m)
    factor *= m;
  double power = 1.0;
  for (int m = 0; m < k - order; ++m)
    power *= t;
  return factor * power;
}

void MincoS3::reset(const Mat63& head_pva, const Mat63& tail_pva, int pieces) {
  if (pieces < 1) throw InputError(fmt::format("MINCO needs at least one piece (got {})", pieces));
  head_ = head_pva;
  tail_ = tail_pva;
  pieces_ = pieces;
  durations_.setZero(pieces);
  lu_.reset(kCoeffs * pieces, 6, 6);
  coeffs_.setZero(kCoeffs * pieces, kDim);
  adjoint_.setZero(kCoeffs * pieces, kDim);
}

void MincoS3::generate(const Mat6X& waypoints, const VecX& durations) {
  if (durations.size() != pieces_ || waypoints.cols() != pieces_ - 1)
    throw InputError(fmt::format("MINCO expects {} durations and {} waypoints (got {} and {})",
                                 pieces_, pieces_ - 1, durations.size(), waypoints.cols()));
  for (int i = 0; i < pieces_; ++i)
    if (!(durations[i] > 0.0) || !std::isfinite(durations[i]))
      throw InputError(
          fmt::format("MINCO duration {} must be positive and finite (got {})", i, durations[i]));
  durations_ = durations;
  lu_.setZero();
  coeffs_.setZero();

  // Head: p, v, a of piece 0 at t = 0.
  for (int d = 0; d < 3; ++d) {
    lu_(d, d) = monomialDerivative(d, d, 0.0);
    coeffs_.row(d) = head_.col(d).transpose();
  }
  // Junctions. Row entries are k!/(k-d)! T^(k-d) for the order-d rows; only in-band entries
  // (k >= d) are written.
  double pw[6];
  for (int i = 0; i + 1 < pieces_; ++i) {
    const double t = durations_[i];
    pw[0] = 1.0;
    for (int k = 1; k < 6; ++k)
      pw[k] = pw[k - 1] * t;
    const int row = 6 * i + 3;
    const int col = 6 * i;
    // jerk continuity
    lu_(row, col + 3) = 6.0;
    lu_(row, col + 4) = 24.0 * pw[1];
    lu_(row, col + 5) = 60.0 * pw[2];
    lu_(row, col + 9) = -6.0;
    // snap continuity
    lu_(row + 1, col + 4) = 24.0;
    lu_(row + 1, col + 5) = 120.0 * pw[1];
    lu_(row + 1, col + 10) = -24.0;
    // position = waypoint, position continuity
    for (int k = 0; k < 6; ++k) {
      lu_(row + 2, col + k) = pw[k];
      lu_(row + 3, col + k) = pw[k];
    }
    lu_(row + 3, col + 6) = -1.0;
    // velocity continuity
    for (int k = 1; k < 6; ++k)
      lu_(row + 4, col + k) = k * pw[k - 1];
    lu_(row + 4, col + 7) = -1.0;
    // acceleration continuity
    for (int k = 2; k < 6; ++k)
      lu_(row + 5, col + k) = k * (k - 1) * pw[k - 2];
    lu_(row + 5, col + 8) = -2.0;
    coeffs_.row(row + 2) = waypoints.col(i).transpose();
  }
  // Tail: p, v, a of the last piece at T.
  const double t_last = durations_[pieces_ - 1];
  const int row = 6 * pieces_ - 3;
  const int col = 6 * (pieces_ - 1);
  for (int d = 0; d < 3; ++d) {
    for (int k = d; k < 6; ++k)
      lu_(row + d, col + k) = monomialDerivative(k, d, t_last);
    coeffs_.row(row + d) = tail_.col(d).transpose();
  }
  const bool ok = lu_.factorize();
  TALON_DEMAND(ok, "MINCO system is singular");
  lu_.solve(coeffs_);
}

double MincoS3::energy() const {
  double e = 0.0;
  for (int i = 0; i < pieces_; ++i) {
    const double t1 = durations_[i], t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const auto c3 = coeffs_.row(6 * i + 3);
    const auto c4 = coeffs_.row(6 * i + 4);
    const auto c5 = coeffs_.row(6 * i + 5);
    e += 36.0 * c3.squaredNorm() * t1 + 144.0 * c3.dot(c4) * t2 +
         (192.0 * c4.squaredNorm() + 240.0 * c3.dot(c5)) * t3 + 720.0 * c4.dot(c5) * t4 +
         720.0 * c5.squaredNorm() * t5;
  }
  return e;
}

void MincoS3::addEnergyGradient(MatX6* grad_c, VecX* grad_T) const {
  for (int i = 0; i < pieces_; ++i) {
    const double t1 = durations_[i], t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const auto c3 = coeffs_.row(6 * i + 3);
    const auto c4 = coeffs_.row(6 * i + 4);
    const auto c5 = coeffs_.row(6 * i + 5);
    grad_c->row(6 * i + 3) += 72.0 * c3 * t1 + 144.0 * c4 * t2 + 240.0 * c5 * t3;
    grad_c->row(6 * i + 4) += 144.0 * c3 * t2 + 384.0 * c4 * t3 + 720.0 * c5 * t4;
    grad_c->row(6 * i + 5) += 240.0 * c3 * t3 + 720.0 * c4 * t4 + 1440.0 * c5 * t5;
    // d/dT of the integral is the integrand at T: ||jerk(T)||^2.
    (*grad_T)[i] += (6.0 * c3 + 24.0 * c4 * t1 + 60.0 * c5 * t2).squaredNorm();
  }
}

void MincoS3::propagateGradient(const MatX6& grad_c, const VecX& grad_T, Mat6X* grad_waypoints,
                                VecX* grad_durations) {
  TALON_DEMAND(grad_c.rows() == coeffs_.rows() && grad_T.size() == pieces_,
               "MINCO gradient sizes do not match the trajectory");
  adjoint_ = grad_c;
  lu_.solveTransposed(adjoint_);
  grad_waypoints->resize(kDim, pieces_ - 1);
  *grad_durations = grad_T;
  for (int i = 0; i + 1 < pieces_; ++i) {
    const int row = 6 * i + 3;
    grad_waypoints->col(i) = adjoint_.row(row + 2).transpose();
    const double t = durations_[i];
    // Rows of (dA/dT_i) c: the next derivative of piece i at T_i.
    const Vec6 snap = pieceDerivative(i, t, 4);
    const Vec6 crackle = pieceDerivative(i, t, 5);
    const Vec6 vel = pieceDerivative(i, t, 1);
    const Vec6 acc = pieceDerivative(i, t, 2);
    const Vec6 jerk = pieceDerivative(i, t, 3);
    (*grad_durations)[i] -= adjoint_.row(row + 0).dot(snap) + adjoint_.row(row + 1).dot(crackle) +
                            adjoint_.row(row + 2).dot(vel) + adjoint_.row(row + 3).dot(vel) +
                            adjoint_.row(row + 4).dot(acc) + adjoint_.row(row + 5).dot(jerk);
  }
  const int last = pieces_ - 1;
  const double t = durations_[last];
  const int row = 6 * pieces_ - 3;
  (*grad_durations)[last] -= adjoint_.row(row + 0).dot(pieceDerivative(last, t, 1)) +
                             adjoint_.row(row + 1).dot(pieceDerivative(last, t, 2)) +
                             adjoint_.row(row + 2).dot(pieceDerivative(last, t, 3));
}

Vec6 MincoS3::pieceDerivative(int piece, double t, int order) const {
  // Horner's scheme on the derivative's coefficients k!/(k-order)! c_k.
  Vec6 out = Vec6::Zero();
  for (int k = 5; k >= order; --k) {
    double factor = 1.0;
    for (int m = k; m > k - order; --m)
      factor *= m;
    out = out * t + factor * coeffs_.row(6 * piece + k).transpose();
  }
  return out;
}

int MincoS3::locate(double t, double* local_t) const {
  int piece = 0;
  double start = 0.0;
  while (piece + 1 < pieces_ && t > start + durations_[piece]) {
    start += durations_[piece];
    ++piece;
  }
  *local_t = std::clamp(t - start, 0.0, durations_[piece]);
  return piece;
}

Vec6 MincoS3::derivative(double t, int order) const {
  double local = 0.0;
  const int piece = locate(t, &local);
  return pieceDerivative(piece, local, order);
}

}  // namespace talon::traj
