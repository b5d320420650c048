#include "talon/opt/inspection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace talon::opt {

namespace {

/// The value a check starts from before the first sample.
double initialValue(CheckKind kind) {
  switch (kind) {
    case CheckKind::kRatio:
      return 0.0;
    case CheckKind::kExcess:
      return -std::numeric_limits<double>::infinity();
    case CheckKind::kClearance:
      return std::numeric_limits<double>::infinity();
    case CheckKind::kHolds:
      return 1.0;
    case CheckKind::kError:
      break;
  }
  return 0.0;
}

/// Whether @p value passes a check of @p spec (a NaN measure is never a violation: the folds
/// drop NaN samples, and a NaN grasp error is reported as it is).
bool passes(const CheckSpec& spec, double value, const UsableCriteria& criteria) {
  switch (spec.kind) {
    case CheckKind::kRatio:
      return !(value > 1.0 + criteria.limit_tolerance);
    case CheckKind::kExcess:
      return !(value > criteria.limit_tolerance);
    case CheckKind::kClearance:
      return !(value < 0.0);
    case CheckKind::kHolds:
      return !(value < 1.0);
    case CheckKind::kError:
      return !(value > spec.threshold);
  }
  return false;
}

}  // namespace

const CheckResult* TrajectoryReport::check(const std::string& key) const {
  for (const CheckResult& c : checks)
    if (c.spec.key == key) return &c;
  return nullptr;
}

TrajectoryReport inspect(const ProblemModel& model, const scene::Condition& condition,
                         const VecX& z, double dt_s, const UsableCriteria& criteria) {
  TrajectoryReport r;
  // A z the optimizer would refuse (1e6 s pieces, NaN) is not inspected: the loop below is
  // bounded by max_duration_s / dt_s.
  const std::string bad = guessProblem(model.settings(), z);
  if (!bad.empty() || !(dt_s >= 1e-4)) {
    r.usable = false;
    r.failure = bad.empty() ? fmt::format("inspection step {} s below 1e-4 s", dt_s)
                            : "invalid trajectory: " + bad;
    return r;
  }
  traj::MincoS3 minco;
  model.buildTrajectory(condition, z, &minco);
  const GraspState grasp = model.graspState(minco, condition);
  r.grasp = graspErrors(model, grasp);
  r.grasp_time_s = grasp.grasp_time_s;
  r.duration_s = minco.totalDuration();

  // The grasp terms' checks at t_g, then one slot per check of every sampled term.
  for (const auto& term : model.graspTerms())
    r.checks.push_back({term->check(criteria), term->measure(grasp), false});
  const SampledTerms& terms = model.sampledTerms();
  std::vector<std::size_t> first(terms.size());
  for (std::size_t k = 0; k < terms.size(); ++k) {
    first[k] = r.checks.size();
    for (CheckSpec& spec : terms[k]->checks(criteria)) {
      const double v0 = initialValue(spec.kind);
      r.checks.push_back({std::move(spec), v0, false});
    }
  }
  std::vector<double> values(r.checks.size());
  for (std::size_t i = 0; i < r.checks.size(); ++i)
    values[i] = r.checks[i].value;

  const int steps = static_cast<int>(std::ceil(r.duration_s / dt_s));
  for (int s = 0; s <= steps; ++s) {
    const double t = std::min(s * dt_s, r.duration_s);
    const Vec6 p = minco.position(t), v = minco.velocity(t);
    const Vec6 a = minco.acceleration(t), j = minco.jerk(t);
    if (!p.allFinite() || !v.allFinite() || !a.allFinite() || !j.allFinite()) {
      r.usable = false;
      r.failure = fmt::format("non-finite state at t = {:.3f} s", t);
      return r;
    }
    // The sample's side of t_g (which side carries the object is the task's).
    const SampleState state = model.sampleState(p, v, a, j, t, t > r.grasp_time_s, condition);
    for (std::size_t k = 0; k < terms.size(); ++k)
      terms[k]->measure(state, criteria, values.data() + first[k]);
  }

  for (std::size_t i = 0; i < r.checks.size(); ++i) {
    CheckResult& c = r.checks[i];
    c.value = values[i];
    c.passed = passes(c.spec, c.value, criteria);
    if (c.spec.kind == CheckKind::kRatio)
      r.worst_limit_ratio = std::max(r.worst_limit_ratio, c.value);
  }
  std::stable_sort(
      r.checks.begin(), r.checks.end(),
      [](const CheckResult& a, const CheckResult& b) { return a.spec.rank < b.spec.rank; });
  for (const CheckResult& c : r.checks)
    if (!c.passed) {
      r.failure = fmt::format(fmt::runtime(c.spec.failure), c.value);
      break;
    }
  r.usable = r.failure.empty();
  return r;
}

}  // namespace talon::opt
