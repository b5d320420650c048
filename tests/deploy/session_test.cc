// deploy::Session: plan, deploy and fly agree with the parts they are made of; a reference the
// simulator refuses is an outcome; the lazily loaded parts are loaded once, from any thread.
#include "talon/deploy/session.h"

#include <gtest/gtest.h>

#include <thread>

#include "talon/core/error.h"

namespace talon::deploy {
namespace {

class SessionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { session_ = new Session(); }
  static void TearDownTestSuite() { delete session_; }
  static inline Session* session_ = nullptr;
};

bool sameOutcome(const sim::Outcome& a, const sim::Outcome& b) {
  return a.events == b.events && a.failure == b.failure && a.tracking_max_m == b.tracking_max_m &&
         a.simulated_s == b.simulated_s && a.object_lift_max_m == b.object_lift_max_m;
}

// plan() is the pipeline's plan from the same initializer, deploy() the deployed planner's
// chosen attempt, and fly() of a plan is fly() of its (condition, z).
TEST_F(SessionTest, PlanDeployAndFlyAreTheirParts) {
  const Session& s = *session_;
  const scene::Condition c = s.pipeline().sampleCondition(21, 3);
  opt::Workspace ws = s.pipeline().makeWorkspace();

  const planner::PlanResult plan = s.plan(c, InitSpec::prior());
  const planner::PlanResult direct = s.pipeline().plan(c, s.prior(), ws);
  ASSERT_TRUE(plan.planned());
  EXPECT_EQ(plan.optimization.z, direct.optimization.z);
  EXPECT_EQ(plan.optimization.objective, direct.optimization.objective);

  const planner::PlanResult heuristic = s.plan(c, InitSpec::heuristic());
  ASSERT_TRUE(heuristic.planned());
  EXPECT_EQ(heuristic.init.method, "heuristic");

  const Deployment d = s.deploy(c);
  const DeployResult r = s.deployed().plan(c, ws);
  ASSERT_EQ(d.result.calls(), r.calls());
  EXPECT_EQ(d.result.ok(), r.ok());
  EXPECT_EQ(d.plan.optimization.z, r.chosen().plan.optimization.z);

  const sim::Outcome a = s.fly(plan, 5);
  const sim::Outcome b = s.fly(c, plan.optimization.z, 5);
  const sim::Outcome again = s.fly(plan, 5);
  EXPECT_TRUE(sameOutcome(a, b));
  EXPECT_TRUE(sameOutcome(a, again));
  EXPECT_GT(a.simulated_s, 1.0);

  // The reference fly() tracks is sampled at the session's one rate.
  const traj::SampledTrajectory ref = s.reference(c, plan.optimization.z);
  ASSERT_GT(ref.size(), 2);
  EXPECT_NEAR(ref.time(1) - ref.time(0), 1.0 / s.referenceRateHz(), 1e-12);
  EXPECT_DOUBLE_EQ(s.referenceRateHz(), s.simSettings().reference_rate_hz);
}

// Durations beyond the simulator's max_reference_s: the outcome not_flown with the reason,
// nothing simulated, no exception; a plan without a trajectory is bad input.
TEST_F(SessionTest, ARefusedReferenceIsTheOutcomeNotFlown) {
  const Session& s = *session_;
  const scene::Condition c = s.pipeline().sampleCondition(21, 4);
  const planner::PlanResult plan = s.plan(c, InitSpec::prior());
  ASSERT_TRUE(plan.planned());
  VecX z = plan.optimization.z;
  const traj::ZLayout layout = s.pipeline().model().layout();
  for (int i = 0; i < layout.pieces(); ++i)
    layout.duration(z, i) = s.simSettings().max_reference_s;
  const sim::Outcome o = s.fly(c, z, 1);
  EXPECT_EQ(o.failure, sim::Failure::kNotFlown);
  EXPECT_EQ(o.events, (std::array<bool, scene::kTaskEvents>{}));
  EXPECT_EQ(o.simulated_s, 0.0);
  EXPECT_FALSE(o.detail.empty());

  planner::PlanResult empty;
  EXPECT_THROW(s.fly(empty, 1), InputError);
}

// The simulator and the prior are loaded on first use, once, whichever thread asks first.
TEST(Session, LazyPartsAreLoadedOnceFromAnyThread) {
  const Session s;
  const sim::Simulator* sims[2] = {nullptr, nullptr};
  const planner::PriorInitializer* priors[2] = {nullptr, nullptr};
  std::thread t0([&] {
    sims[0] = &s.simulator();
    priors[0] = &s.prior();
  });
  std::thread t1([&] {
    priors[1] = &s.prior();
    sims[1] = &s.simulator();
  });
  t0.join();
  t1.join();
  EXPECT_NE(sims[0], nullptr);
  EXPECT_EQ(sims[0], sims[1]);
  EXPECT_NE(priors[0], nullptr);
  EXPECT_EQ(priors[0], priors[1]);
}

TEST(Session, InitSpecParsesTheCommandLinesWords) {
  EXPECT_EQ(InitSpec::parse("heuristic").kind, InitSpec::Kind::kHeuristic);
  EXPECT_EQ(InitSpec::parse("prior").kind, InitSpec::Kind::kPrior);
  const InitSpec f = InitSpec::parse("traj.json");
  EXPECT_EQ(f.kind, InitSpec::Kind::kFile);
  EXPECT_EQ(f.path, "traj.json");
  EXPECT_THROW(InitSpec::parse(""), InputError);
}

}  // namespace
}  // namespace talon::deploy
