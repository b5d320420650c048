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
  /// Solves A X = B in place (B is n x k, row-major with k fixed) after factorize().
  template <class Matrix>
  void solve(Matrix& b) const;
  /// Solves A^T X = B in place (B is n x k, row-major with k fixed) after factorize().
  template <class Matrix>
  void solveTransposed(Matrix& b) const;
  /// The dimension n.
  int size() const { return n_; }

 private:
  int n_ = 0, lower_ = 0, upper_ = 0, width_ = 0;
  std::vector<double> band_;
};

namespace detail {
/// row_i -= factor * row_k for a row-major matrix with K columns (contiguous rows).
template <int K>
inline void axpyRow(double* row_i, const double* row_k, double factor) {
  for (int c = 0; c < K; ++c)
    row_i[c] -= factor * row_k[c];
}
}  // namespace detail

template <class Matrix>
void BandedLu::solve(Matrix& b) const {
  static_assert(Matrix::IsRowMajor && Matrix::ColsAtCompileTime != Eigen::Dynamic,
                "BandedLu solves row-major matrices with a fixed number of columns");
  constexpr int kCols = Matrix::ColsAtCompileTime;
  double* data = b.data();
  const double* band = band_.data();
  for (int k = 0; k < n_; ++k) {
    const int end = std::min(k + lower_, n_ - 1);
    for (int i = k + 1; i <= end; ++i) {
      const double l = band[i * width_ + (k - i + lower_)];
      if (l != 0.0) detail::axpyRow<kCols>(data + i * kCols, data + k * kCols, l);
    }
  }
  for (int k = n_ - 1; k >= 0; --k) {
    const double inv = 1.0 / band[k * width_ + lower_];
    for (int c = 0; c < kCols; ++c)
      data[k * kCols + c] *= inv;
    const int begin = std::max(0, k - upper_);
    for (int i = begin; i < k; ++i) {
      const double u = band[i * width_ + (k - i + lower_)];
      if (u != 0.0) detail::axpyRow<kCols>(data + i * kCols, data + k * kCols, u);
    }
  }
}

template <class Matrix>
void BandedLu::solveTransposed(Matrix& b) const {
  static_assert(Matrix::IsRowMajor && Matrix::ColsAtCompileTime != Eigen::Dynamic,
                "BandedLu solves row-major matrices with a fixed number of columns");
  constexpr int kCols = Matrix::ColsAtCompileTime;
  double* data = b.data();
  const double* band = band_.data();
  // A^T = U^T L^T: forward with U^T, then backward with L^T.
  for (int k = 0; k < n_; ++k) {
    const double inv = 1.0 / band[k * width_ + lower_];
    for (int c = 0; c < kCols; ++c)
      data[k * kCols + c] *= inv;
    const int end = std::min(k + upper_, n_ - 1);
    for (int j = k + 1; j <= end; ++j) {
      const double u = band[k * width_ + (j - k + lower_)];
      if (u != 0.0) detail::axpyRow<kCols>(data + j * kCols, data + k * kCols, u);
    }
  }
  for (int k = n_ - 1; k >= 0; --k) {
    const int begin = std::max(0, k - lower_);
    for (int j = begin; j < k; ++j) {
      const double l = band[k * width_ + (j - k + lower_)];
      if (l != 0.0) detail::axpyRow<kCols>(data + j * kCols, data + k * kCols, l);
    }
  }
}

}  // namespace talon::traj
