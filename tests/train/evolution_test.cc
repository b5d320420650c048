#include "talon/train/evolution.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/opt/optimizer.h"
#include "talon/train/trainer.h"

namespace talon::learn {
namespace {

class EvolutionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pipeline_ = new planner::Pipeline(planner::Pipeline::load());
    // A deliberately poor prior: trained on optimized trajectories blurred by 0.3 m of noise.
    const auto heuristic = pipeline_->heuristic();
    const traj::ZLayout layout = pipeline_->layout();
    const int n = 60;
    MatX c(n, 6), z(n, layout.size());
    Rng rng(5);
    for (int k = 0; k < n; ++k) {
      const scene::Condition cond = pipeline_->sampleCondition(55, k);
      const planner::PlanResult r = pipeline_->plan(cond, *heuristic, nullptr, {false});
      c.row(k) = cond.vector().transpose();
      z.row(k) = r.optimization.z.transpose();
      for (int i = 0; i < layout.waypointEntries(); ++i)
        z(k, i) += 0.3 * rng.normal() * (layout.isPlatform(i) ? 1.0 : 0.1);
    }
    PriorTrainSettings s;
    s.hidden = {64, 64};
    s.max_epochs = 60;
    s.learning_rate = 1e-3;
    s.batch_size = 32;
    poor_ = new TrajectoryPrior(trainPrior(c, z, s, nullptr));
  }
  static void TearDownTestSuite() {
    delete poor_;
    delete pipeline_;
  }
  static EvolutionSettings small() {
    EvolutionSettings s;
    s.conditions_per_round = 12;
    s.candidates = {6, 4, 3};
    s.sigma = {0.5, 0.3, 0.2};
    s.schedule_rounds = 5;
    s.update_steps = 60;
    s.batch_size = 64;
    s.learning_rate = 1e-3;
    s.seed = 3;
    return s;
  }
  static inline planner::Pipeline* pipeline_ = nullptr;
  static inline TrajectoryPrior* poor_ = nullptr;
};

TEST_F(EvolutionTest, LowersTheObjectiveOfTheNominalCandidates) {
  EvolutionSettings s = small();
  s.selected_target = 12 * 6;
  std::vector<RoundStats> history;
  evolve(*poor_, *pipeline_, s, 2, "", &history);
  ASSERT_GE(history.size(), 6u);
  const double first = history.front().nominal_mean_objective;
  double last = 0.0;
  for (std::size_t i = history.size() - 2; i < history.size(); ++i)
    last += history[i].nominal_mean_objective / 2;
  EXPECT_LT(last, first) << "nominal mean J " << first << " -> " << last;
}

TEST_F(EvolutionTest, ResumedRunEqualsUninterruptedRun) {
  const std::string a = "/tmp/talon_evolve_test_a", b = "/tmp/talon_evolve_test_b";
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  EvolutionSettings s = small();
  s.selected_target = 36;
  const TrajectoryPrior whole = evolve(*poor_, *pipeline_, s, 2, a, nullptr);
  EvolutionSettings first = s;
  first.selected_target = 12;  // "killed" after the first round
  evolve(*poor_, *pipeline_, first, 2, b, nullptr);
  const TrajectoryPrior resumed =
      evolve(*poor_, *pipeline_, s, 1, b, nullptr);  // other thread count
  ASSERT_EQ(whole.mlp().layers().size(), resumed.mlp().layers().size());
  for (std::size_t i = 0; i < whole.mlp().layers().size(); ++i) {
    EXPECT_EQ(whole.mlp().layers()[i].weight, resumed.mlp().layers()[i].weight) << "layer " << i;
    EXPECT_EQ(whole.mlp().layers()[i].bias, resumed.mlp().layers()[i].bias) << "layer " << i;
  }
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

}  // namespace
}  // namespace talon::learn
