#include "talon/traj/banded_lu.h"

#include <algorithm>

namespace talon::traj {

void BandedLu::reset(int n, int lower, int upper) {
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  width_ = lower + upper + 1;
  band_.assign(static_cast<std::size_t>(n) * width_, 0.0);
}

void BandedLu::setZero() {
  std::fill(band_.begin(), band_.end(), 0.0);
}

bool BandedLu::factorize() {
  double* band = band_.data();
  for (int k = 0; k < n_; ++k) {
    const double pivot = band[k * width_ + lower_];
    if (pivot == 0.0) return false;
    const int row_end = std::min(k + lower_, n_ - 1);
    const int col_end = std::min(k + upper_, n_ - 1);
    const double* row_k = band + k * width_ + lower_ - k;  // row_k[j] = A(k, j)
    for (int i = k + 1; i <= row_end; ++i) {
      double* row_i = band + i * width_ + lower_ - i;  // row_i[j] = A(i, j)
      if (row_i[k] == 0.0) continue;
      const double l = (row_i[k] /= pivot);
      for (int j = k + 1; j <= col_end; ++j)
        row_i[j] -= l * row_k[j];
    }
  }
  return true;
}

}  // namespace talon::traj
