/// @file
/// A success rate as the evaluations' documents write it: count, of, rate and its 95 % Wilson
/// interval (`talon eval mission`, `talon eval moving`).
#pragma once

#include <nlohmann/json.hpp>

#include "talon/core/statistics.h"

namespace talon::experiments {

/// {"count": k, "of": n, "rate": k / n (0 for no trials), "ci95": [lo, hi]}.
inline nlohmann::ordered_json rateJson(int k, int n) {
  const Interval ci = wilson(k, n);
  return {{"count", k}, {"of", n}, {"rate", n > 0 ? double(k) / n : 0.0}, {"ci95", {ci.lo, ci.hi}}};
}

}  // namespace talon::experiments
