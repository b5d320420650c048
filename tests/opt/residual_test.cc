// A requirement is one residual term: a term added to a model (here a speed cap written in
// this file alone and registered with ProblemModel::withTerm) is penalized by the optimizer and
// checked by the inspection under its own name.
#include "talon/opt/residual.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "finite_difference.h"
#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"
#include "talon/opt/problem.h"

namespace talon::opt {
namespace {

/// ||v_b|| <= cap, a test requirement tighter than the robot's speed limit.
class SpeedCap final : public SampledTerm {
 public:
  SpeedCap(double cap_m_s, double lambda) : cap_(cap_m_s), lambda_(lambda) {}
  Term category() const override { return Term::kSpeed; }
  std::vector<CheckSpec> checks(const UsableCriteria&) const override {
    return {{"speed_cap_ratio", CheckKind::kRatio, 200, "speed cap"}};
  }
  void penalize(const SampleState& s, Penalty& penalty, SampleGradient* g) const override {
    if (double d = penalty(Term::kSpeed, lambda_, s.v_b.squaredNorm() - cap_ * cap_)) {
      g->v_b += 2.0 * d * s.v_b;
      g->active = true;
    }
  }
  void measure(const SampleState& s, const UsableCriteria&, double* values) const override {
    values[0] = std::max(values[0], s.v_b.norm() / cap_);
  }

 private:
  double cap_, lambda_;
};

constexpr double kCap = 1.2;  // [m/s]

struct Fixture {
  robot::RobotParams robot;
  scene::Scene scene = scene::loadScene(scene::defaultScenePath());
  ProblemModel base{robot, scene, loadOptimizerSettings(defaultOptimizerPath())};
  ProblemModel capped = base.withTerm(std::make_shared<SpeedCap>(kCap, 1e3));
  init::HeuristicInitializer heuristic{robot, scene, init::HeuristicSettings{}, traj::ZLayout{}};

  scene::Condition condition(int k) const {
    return scene::ConditionSampler(scene, robot.platform.collision_radius_m + 0.03,
                                   robot.platform.p_B_D_m + robot.delta.home_D_m, 0.06)
        .sample(31, k);
  }
  VecX guess(const scene::Condition& c) const {
    const Endpoints e = base.endpoints(c);
    const init::HeuristicResult h = heuristic.initialize(e.start_W, e.end_W);
    EXPECT_TRUE(h.ok) << h.message;
    return h.z;
  }
};

TEST(ResidualTerm, TheOptimizerAndTheInspectionBothSeeANewTerm) {
  const Fixture f;
  ASSERT_EQ(f.capped.sampledTerms().size(), f.base.sampledTerms().size() + 1);
  Workspace ws(f.base), ws_capped(f.capped);
  int checked = 0;
  for (int k = 0; k < 20 && checked < 2; ++k) {
    const scene::Condition c = f.condition(k);
    const VecX z0 = f.guess(c);
    const OptimizationResult free = optimize(f.base, c, z0, ws);
    const TrajectoryReport free_report = inspect(f.base, c, free.z);
    if (!free_report.usable) continue;
    // The base model knows nothing of the cap.
    EXPECT_EQ(free_report.check("speed_cap_ratio"), nullptr);
    // Judged with the cap, the free plan is too fast where it flies fastest.
    const TrajectoryReport judged = inspect(f.capped, c, free.z);
    const CheckResult* cap = judged.check("speed_cap_ratio");
    ASSERT_NE(cap, nullptr);
    if (!(cap->value > 1.1)) continue;  // this plan happens to be slow
    EXPECT_FALSE(cap->passed);
    EXPECT_FALSE(judged.usable);
    EXPECT_EQ(judged.failure, "speed cap");
    // The objective sees it: J grows by exactly the term's penalty (in the speed category).
    const VecX x = f.base.variablesFromZ(free.z);
    const double j_free = f.base.evaluate(c, x, nullptr, ws);
    const double speed_free = ws.terms()[static_cast<int>(Term::kSpeed)];
    const double j_capped = f.capped.evaluate(c, x, nullptr, ws_capped);
    const double speed_capped = ws_capped.terms()[static_cast<int>(Term::kSpeed)];
    EXPECT_GT(speed_capped, speed_free);
    EXPECT_NEAR(j_capped - j_free, speed_capped - speed_free, 1e-9 * j_capped);
    // Optimized under the cap, the plan keeps it (within the inspection's tolerance).
    const OptimizationResult slow = optimize(f.capped, c, z0, ws_capped);
    const TrajectoryReport slow_report = inspect(f.capped, c, slow.z);
    ASSERT_NE(slow_report.check("speed_cap_ratio"), nullptr);
    EXPECT_LE(slow_report.check("speed_cap_ratio")->value, 1.02);
    EXPECT_LT(slow_report.check("speed_cap_ratio")->value, cap->value);
    EXPECT_GT(slow_report.duration_s, free_report.duration_s);  // slower, so longer
    ++checked;
  }
  EXPECT_EQ(checked, 2) << "no condition flew faster than the cap";
}

TEST(ResidualTerm, ItsGradientMatchesFiniteDifferences) {
  const Fixture f;
  Workspace ws(f.capped);
  Rng rng(5);
  int checked = 0;
  for (int k = 0; k < 10; ++k) {
    const scene::Condition c = f.condition(k);
    VecX z = f.guess(c);
    for (int i = 0; i < 6; ++i)
      z[30 + i] *= 0.6 * std::exp(0.1 * rng.normal());  // faster: the cap binds
    const VecX x = f.capped.variablesFromZ(z);
    VecX grad;
    f.capped.evaluate(c, x, &grad, ws);
    const double err = test::bestRelativeError(
        [&](const VecX& y) { return f.capped.evaluate(c, y, nullptr, ws); }, x, grad);
    EXPECT_LE(err, test::kFdRelTol) << "condition " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 10);
}

TEST(ResidualTerm, EveryDefaultTermHasAUniqueCheck) {
  const Fixture f;
  const TrajectoryReport r = inspect(f.base, f.condition(0), f.guess(f.condition(0)));
  // 3 grasp errors; speed, thrust (2), tilt, body rate, reachability, joint limits, servo
  // rates, platform, arm, the pads vs tables and obstacles, the carried object vs the tables,
  // the end effector vs the object, ground.
  ASSERT_EQ(r.checks.size(), 17u);
  for (std::size_t i = 0; i < r.checks.size(); ++i)
    for (std::size_t j = i + 1; j < r.checks.size(); ++j)
      EXPECT_NE(r.checks[i].spec.key, r.checks[j].spec.key);
  EXPECT_TRUE(std::is_sorted(
      r.checks.begin(), r.checks.end(),
      [](const CheckResult& a, const CheckResult& b) { return a.spec.rank < b.spec.rank; }));
}

}  // namespace
}  // namespace talon::opt
