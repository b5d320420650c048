/// @file
/// Payload checksums for models and datasets: FNV-1a 64 over bytes, written "fnv1a64:<16 hex>".
/// It detects corruption (a flipped bit, a truncation), not tampering.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "talon/core/types.h"

namespace talon {

/// Incremental FNV-1a 64.
class Checksum {
 public:
  /// Mixes @p n bytes at @p data.
  void add(const void* data, std::size_t n);
  /// Mixes a string's bytes and its length (so "ab","c" differs from "a","bc").
  void add(std::string_view text);
  /// Mixes one double's 8 bytes.
  void add(double value) { add(&value, sizeof value); }
  /// Mixes every entry of @p m as a double, row by row (shape not included).
  void addRowMajor(const MatX& m) {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index k = 0; k < m.cols(); ++k)
        add(m(r, k));
  }
  /// "fnv1a64:%016x".
  std::string hex() const;

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

}  // namespace talon
