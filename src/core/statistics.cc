#include "talon/core/statistics.h"

#include <algorithm>
#include <cmath>

namespace talon {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

Interval wilson(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.96, n = trials, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

MeanInterval meanInterval(const std::vector<double>& values) {
  MeanInterval m;
  m.n = static_cast<int>(values.size());
  if (values.empty()) {
    m.mean = std::nan("");
    m.ci95 = {m.mean, m.mean};
    return m;
  }
  double sum = 0.0;
  for (const double v : values)
    sum += v;
  m.mean = sum / m.n;
  double squares = 0.0;
  for (const double v : values)
    squares += (v - m.mean) * (v - m.mean);
  const double half = m.n > 1 ? 1.96 * std::sqrt(squares / (m.n - 1) / m.n) : 0.0;
  m.ci95 = {m.mean - half, m.mean + half};
  return m;
}

MeanInterval pairedRateDifference(int only_b, int only_a, int n) {
  MeanInterval m;
  m.n = n;
  if (n <= 0) {
    m.mean = std::nan("");
    m.ci95 = {m.mean, m.mean};
    return m;
  }
  m.mean = static_cast<double>(only_b - only_a) / n;
  // Agresti and Min (2005): the Wald interval after adding 1/2 to each of the four cells, which
  // keeps its width when every trial is concordant or all discordant ones go one way.
  const double b = only_b + 0.5, a = only_a + 0.5, n2 = n + 2.0;
  const double d = (b - a) / n2;
  const double variance = std::max(0.0, (b + a) / n2 - d * d) / n2;
  const double half = 1.96 * std::sqrt(variance);
  m.ci95 = {std::max(-1.0, d - half), std::min(1.0, d + half)};
  return m;
}

}  // namespace talon
