#include "talon/deploy/deployed_planner.h"

#include <gtest/gtest.h>

#include "talon/core/error.h"

namespace talon::deploy {
namespace {

class DeployedPlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { pipeline_ = new planner::Pipeline(planner::Pipeline::load()); }
  static void TearDownTestSuite() { delete pipeline_; }
  static DeployedPlanner planner(double tau) {
    critic::ScoreSettings s = critic::loadCriticSettings(critic::defaultCriticPath()).score;
    s.calibrated_tau = false;
    s.tau = tau;
    return DeployedPlanner(*pipeline_, *pipeline_->prior(learn::defaultOnlinePriorPath()),
                           critic::Critic::load(critic::defaultCriticModelPath()), s,
                           loadDeploySettings(defaultDeployPath()));
  }
  static inline planner::Pipeline* pipeline_ = nullptr;
};

// The rule: accept the first passed candidate whose score reaches tau_EAC; otherwise the next
// fixed perturbation, at most max_calls calls, each rejection explained.
TEST_F(DeployedPlannerTest, AcceptsOrRetriesUpToTheCallLimit) {
  const scene::Condition c = pipeline_->sampleCondition(11, 4);
  opt::Workspace ws = pipeline_->makeWorkspace();
  const DeployResult easy = planner(-1e3).plan(c, ws);
  ASSERT_TRUE(easy.ok());
  EXPECT_EQ(easy.calls(), 1);
  EXPECT_EQ(easy.chosen().plan.init.method, "online");
  EXPECT_TRUE(easy.chosen().rejection.empty());
  // Each call optimizes the prediction (a PlanOptions brace list once turned this off).
  EXPECT_NE(easy.chosen().plan.optimization.status, opt::SolveStatus::kNotOptimized);
  EXPECT_GT(easy.chosen().plan.optimization.iterations, 0);
  EXPECT_GT(easy.timings.total_ms, 0.0);
  EXPECT_GE(easy.timings.total_ms, easy.timings.solve_ms + easy.timings.critic_ms);

  // A threshold no score reaches (s = -E <= 0): four calls, all rejected with the reason.
  const DeployResult none = planner(0.0).plan(c, ws);
  EXPECT_FALSE(none.ok());
  ASSERT_EQ(none.calls(), 4);
  // Each rejection names its reason: the score, or (a perturbed start that tau_iter does not
  // bring back) the pass test; the nominal passes and is rejected by its score.
  EXPECT_NE(none.attempts[0].rejection.find("below tau_EAC"), std::string::npos)
      << none.attempts[0].rejection;
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(none.attempts[k].call, k);
    const std::string& why = none.attempts[k].rejection;
    EXPECT_TRUE(why.find("below tau_EAC") != std::string::npos ||
                why.find("above tau_J") != std::string::npos)
        << why;
  }
  // The perturbed initializations differ from the prediction, the same for every run.
  EXPECT_GT((none.attempts[1].plan.init.z - none.attempts[0].plan.init.z).norm(), 1e-3);
  const DeployResult again = planner(0.0).plan(c, ws);
  EXPECT_EQ((again.attempts[2].plan.init.z - none.attempts[2].plan.init.z).norm(), 0.0);
  // The score of the nominal attempt is the critic's on its features.
  const critic::CriticEvaluation e = planner(0.0).judge(c, none.attempts[0].plan.optimization.z);
  EXPECT_DOUBLE_EQ(e.score, none.attempts[0].critic.score);
  // The report names every attempt.
  const nlohmann::ordered_json j = deploymentJson(none);
  EXPECT_EQ(j["calls"], 4);
  EXPECT_EQ(j["attempts"].size(), 4u);
}

}  // namespace
}  // namespace talon::deploy
