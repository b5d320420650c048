/// @file
/// LU factorization without pivoting of a banded matrix, with solves for A x = b and
/// A^T x = b. Written here rather than taken from Eigen because Eigen has no banded LU; it is
/// the inner loop of every MINCO evaluation (see docs/DECISIONS.md).
#pragma once

#include <algorithm>
#include <vector>

#include "talon/core/error.h"
#include "talon/core/types.h"

namespace talon::traj {

/// An n x n matrix with lower bandwidth p and upper bandwidth q, factorized in place as LU
/// (unit lower L). Suitable only for matrices whose leading minors are nonsingular, such as the
/// MINCO system with its rows ordered as in MincoS3.
class BandedLu {
 public:
  /// Sizes the storage and zeroes it.
  void reset(int n, int lower, int upper);
  /// Zeroes all entries, keeping the size.
  void setZero();
  /// Entry (i, j); |i - j| must lie within the band.
  double& operator()(int i, int j) {
    TALON_ASSERT(j - i <= upper_ && i - j <= lower_);
    return band_[i * width_ + (j - i + lower_)];
  }
  double operator()(int i, int j) const { return band_[i * width_ + (j - i + lower_)]; }
  /// Factorizes in place. Returns false if a zero pivot is met.
  bool factorize();
  /// Solves A X = B in place (B is n x k) after factorize().
  template <class Matrix>
  void solve(Matrix& b) const;
  /// Solves A^T X = B in place (B is n x k) after factorize().
  template <class Matrix>
  void solveTransposed(Matrix& b) const;
  /// The dimension n.
  int size() const { return n_; }

 private:
  int n_ = 0, lower_ = 0, upper_ = 0, width_ = 0;
  std::vector<double> band_;
};

template <class Matrix>
void BandedLu::solve(Matrix& b) const {
  for (int k = 0; k < n_; ++k) {
    const int end = std::min(k + lower_, n_ - 1);
    for (int i = k + 1; i <= end; ++i)
      b.row(i) -= (*this)(i, k) * b.row(k);
  }
  for (int k = n_ - 1; k >= 0; --k) {
    b.row(k) /= (*this)(k, k);
    const int begin = std::max(0, k - upper_);
    for (int i = begin; i < k; ++i)
      b.row(i) -= (*this)(i, k) * b.row(k);
  }
}

template <class Matrix>
void BandedLu::solveTransposed(Matrix& b) const {
  // A^T = U^T L^T: forward with U^T, then backward with L^T.
  for (int k = 0; k < n_; ++k) {
    b.row(k) /= (*this)(k, k);
    const int end = std::min(k + upper_, n_ - 1);
    for (int j = k + 1; j <= end; ++j)
      b.row(j) -= (*this)(k, j) * b.row(k);
  }
  for (int k = n_ - 1; k >= 0; --k) {
    const int begin = std::max(0, k - lower_);
    for (int j = begin; j < k; ++j)
      b.row(j) -= (*this)(k, j) * b.row(k);
  }
}

}  // namespace talon::traj
