#include "talon/critic/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "talon/core/error.h"
#include "talon/core/rng.h"

namespace talon::critic {

SceneSplit splitByScene(const VecX& scene, double validation, double calibration, double test,
                        std::uint64_t seed) {
  std::map<long, std::vector<int>> rows;
  for (Eigen::Index i = 0; i < scene.size(); ++i)
    rows[std::lround(scene[i])].push_back(static_cast<int>(i));
  std::vector<long> ids;
  for (const auto& [id, r] : rows)
    ids.push_back(id);
  Rng rng(seed);
  for (int i = static_cast<int>(ids.size()) - 1; i > 0; --i)
    std::swap(ids[i], ids[rng.index(i + 1)]);
  const int n = static_cast<int>(ids.size());
  // A split with a positive fraction gets at least one scene when there are enough to leave
  // the training split some.
  auto count = [&](double f) {
    const int k = static_cast<int>(std::floor(f * n));
    return f > 0.0 && k == 0 && n >= 4 ? 1 : k;
  };
  const int n_test = count(test), n_cal = count(calibration), n_val = count(validation);
  SceneSplit s;
  for (int k = 0; k < n; ++k) {
    std::vector<int>* to = k < n_test                   ? &s.test
                           : k < n_test + n_cal         ? &s.calibration
                           : k < n_test + n_cal + n_val ? &s.validation
                                                        : &s.train;
    const auto& r = rows[ids[k]];
    to->insert(to->end(), r.begin(), r.end());
  }
  for (auto* v : {&s.train, &s.validation, &s.calibration, &s.test})
    std::sort(v->begin(), v->end());
  return s;
}

double rocAuc(const VecX& score, const VecX& label) {
  TALON_DEMAND(score.size() == label.size(), "rocAuc: sizes differ");
  std::vector<int> order(score.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return score[a] < score[b]; });
  // Mann-Whitney U with mid-ranks for ties.
  double rank_sum = 0.0;
  long pos = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && score[order[j + 1]] == score[order[i]])
      ++j;
    const double mid = 0.5 * (i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k)
      if (label[order[k]] > 0.5) {
        rank_sum += mid;
        ++pos;
      }
    i = j + 1;
  }
  const long neg = static_cast<long>(order.size()) - pos;
  if (pos == 0 || neg == 0) return std::numeric_limits<double>::quiet_NaN();
  return (rank_sum - 0.5 * pos * (pos + 1.0)) / (static_cast<double>(pos) * neg);
}

std::vector<ReliabilityBin> reliability(const VecX& p, const VecX& label, int bins) {
  std::vector<ReliabilityBin> out(bins);
  for (int b = 0; b < bins; ++b) {
    out[b].lo = static_cast<double>(b) / bins;
    out[b].hi = static_cast<double>(b + 1) / bins;
  }
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const int b = std::clamp(static_cast<int>(p[i] * bins), 0, bins - 1);
    ++out[b].count;
    out[b].predicted += p[i];
    out[b].observed += label[i] > 0.5;
  }
  for (ReliabilityBin& b : out)
    if (b.count > 0) {
      b.predicted /= b.count;
      b.observed /= b.count;
    }
  return out;
}

double expectedCalibrationError(const std::vector<ReliabilityBin>& bins) {
  double err = 0.0;
  long n = 0;
  for (const ReliabilityBin& b : bins) {
    err += b.count * std::abs(b.predicted - b.observed);
    n += b.count;
  }
  return n > 0 ? err / n : 0.0;
}

PairRanking pairRanking(const VecX& score, const VecX& complete, const VecX& scene) {
  std::map<long, std::vector<int>> rows;
  for (Eigen::Index i = 0; i < scene.size(); ++i)
    rows[std::lround(scene[i])].push_back(static_cast<int>(i));
  PairRanking r;
  double right = 0.0;
  for (const auto& [id, idx] : rows)
    for (int a : idx)
      for (int b : idx)
        if (complete[a] > 0.5 && complete[b] < 0.5) {
          ++r.pairs;
          right += score[a] > score[b] ? 1.0 : (score[a] == score[b] ? 0.5 : 0.0);
        }
  r.accuracy = r.pairs > 0 ? right / r.pairs : std::numeric_limits<double>::quiet_NaN();
  return r;
}

DeployReplay replayDeployment(double tau, const VecX& score, const VecX& passed,
                              const VecX& complete, const VecX& scene, const VecX& call,
                              int calls) {
  std::map<long, std::vector<int>> by_call;  // scene -> row of each call
  for (Eigen::Index i = 0; i < scene.size(); ++i) {
    const int k = static_cast<int>(std::lround(call[i]));
    if (k < 0 || k >= calls) continue;
    auto& v = by_call[std::lround(scene[i])];
    v.resize(calls, -1);
    v[k] = static_cast<int>(i);
  }
  DeployReplay r;
  r.tau = tau;
  double done = 0.0, used = 0.0;
  for (const auto& [id, rows] : by_call) {
    ++r.scenes;
    int accepted = -1, k = 0;
    for (; k < calls; ++k) {
      const int i = rows[k];
      if (i >= 0 && passed[i] > 0.5 && score[i] >= tau) {
        accepted = i;
        break;
      }
    }
    used += accepted >= 0 ? k + 1 : calls;
    if (accepted >= 0)
      done += complete[accepted] > 0.5;
    else
      ++r.unaccepted;
  }
  r.complete_rate = r.scenes > 0 ? done / r.scenes : 0.0;
  r.mean_calls = r.scenes > 0 ? used / r.scenes : 0.0;
  return r;
}

DeployReplay calibrateTau(const VecX& score, const VecX& passed, const VecX& complete,
                          const VecX& scene, const VecX& call, int calls) {
  std::vector<double> taus{-std::numeric_limits<double>::infinity()};
  for (Eigen::Index i = 0; i < score.size(); ++i)
    if (call[i] >= 0) taus.push_back(score[i]);
  std::sort(taus.begin(), taus.end());
  taus.erase(std::unique(taus.begin(), taus.end()), taus.end());
  DeployReplay best;
  bool first = true;
  for (double tau : taus) {
    const DeployReplay r = replayDeployment(tau, score, passed, complete, scene, call, calls);
    if (first || r.complete_rate > best.complete_rate) {  // strictly better: keeps the lowest
      best = r;
      first = false;
    }
  }
  if (!std::isfinite(best.tau)) best.tau = taus.size() > 1 ? taus[1] - 1.0 : -1e3;  // same rows
  return best;
}

}  // namespace talon::critic
