#include "talon/core/rng.h"

#include <cmath>

#include "talon/core/error.h"

namespace talon {

namespace {
std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

Rng Rng::forStream(std::uint64_t seed, std::uint64_t index) {
  return Rng(splitMix64(splitMix64(seed) ^ splitMix64(index + 0x632BE59BD9B4E019ull)));
}

double Rng::uniform() {
  // 53 random bits -> [0, 1).
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  if (has_cached_normal_) {
    has_cached_normal_ = false;
    return cached_normal_;
  }
  double u1 = uniform();
  while (u1 <= 0.0)
    u1 = uniform();
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  cached_normal_ = radius * std::sin(angle);
  has_cached_normal_ = true;
  return radius * std::cos(angle);
}

std::uint64_t Rng::index(std::uint64_t n) {
  TALON_DEMAND(n > 0, "Rng::index needs n > 0");
  // Rejection sampling for an unbiased draw.
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x = engine_();
  while (x >= limit)
    x = engine_();
  return x % n;
}

VecX Rng::uniform(const VecX& lo, const VecX& hi) {
  TALON_DEMAND(lo.size() == hi.size(), "Rng::uniform bounds differ in size");
  VecX out(lo.size());
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    out[i] = uniform(lo[i], hi[i]);
  return out;
}

VecX Rng::normalVector(int n) {
  VecX out(n);
  for (int i = 0; i < n; ++i)
    out[i] = normal();
  return out;
}

}  // namespace talon
