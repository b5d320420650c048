/// @file
/// Eigen aliases used throughout Talon. Fixed-size types for 3- and 6-vectors, dynamic types
/// for everything whose size depends on the problem (number of pieces, samples).
#pragma once

// GCC 12 reports false -Wmaybe-uninitialized / -Wuninitialized / -Warray-bounds inside its own
// AVX-512 intrinsics (avx512fintrin.h, GCC bug 105593) wherever Eigen's packets are inlined
// under -march=native. The diagnostics are located in the intrinsics header, so ignoring them
// for the lines included here silences only third-party code: project code keeps every warning.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif
#include <Eigen/Core>
#include <Eigen/Geometry>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace talon {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// A (rows x 3) row-major-friendly matrix, e.g. a stack of 3-vectors.
using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
/// A (rows x 6) row-major matrix, e.g. MINCO coefficients for D = 6 (one contiguous row per
/// coefficient, so that row operations in the banded solve are vectorized).
using MatX6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
/// A (6 x cols) matrix, e.g. whole-body waypoints stored one per column.
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// A (6 x 3) matrix: [position, velocity, acceleration] of a 6-D point, one column each.
using Mat63 = Eigen::Matrix<double, 6, 3>;

/// Gravity direction: world z is up, so gravity acts along -e3.
inline Vec3 e3() {
  return Vec3::UnitZ();
}

/// Degrees to radians.
constexpr double deg2rad(double deg) {
  return deg * 0.017453292519943295;
}
/// Radians to degrees.
constexpr double rad2deg(double rad) {
  return rad * 57.29577951308232;
}

}  // namespace talon
