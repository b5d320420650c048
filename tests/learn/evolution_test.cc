#include "talon/learn/evolution.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/learn/trainer.h"
#include "talon/opt/optimizer.h"

namespace talon::learn {
namespace {

class EvolutionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new scene::Scene(scene::loadScene(scene::defaultScenePath()));
    optimizer_ =
        new opt::OptimizerSettings(opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
    // A deliberately poor prior: trained on optimized trajectories blurred by 0.3 m of noise.
    const init::HeuristicInitializer h(robot_, *scene_, init::HeuristicSettings{});
    opt::WholeBodyProblem problem(robot_, *scene_, *optimizer_);
    const int n = 60;
    MatX c(n, 6), z(n, 36);
    Rng rng(5);
    for (int k = 0; k < n; ++k) {
      const scene::Condition cond = scene::sampleCondition(scene_->conditions, 55, k);
      problem.setCondition(cond);
      const opt::OptimizationResult r =
          opt::optimize(problem, h.initialize(problem.start(), problem.end()).z);
      c.row(k) = cond.vector().transpose();
      z.row(k) = r.z.transpose();
      for (int i = 0; i < 30; ++i)
        z(k, i) += 0.3 * rng.normal() * (i % 6 < 3 ? 1.0 : 0.1);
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
    delete optimizer_;
    delete scene_;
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
  static inline robot::RobotParams robot_;
  static inline scene::Scene* scene_ = nullptr;
  static inline opt::OptimizerSettings* optimizer_ = nullptr;
  static inline TrajectoryPrior* poor_ = nullptr;
};

TEST_F(EvolutionTest, LowersTheObjectiveOfTheNominalCandidates) {
  EvolutionSettings s = small();
  s.selected_target = 12 * 6;
  std::vector<RoundStats> history;
  evolve(*poor_, robot_, *scene_, *optimizer_, s, 2, "", &history);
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
  const TrajectoryPrior whole = evolve(*poor_, robot_, *scene_, *optimizer_, s, 2, a, nullptr);
  EvolutionSettings first = s;
  first.selected_target = 12;  // "killed" after the first round
  evolve(*poor_, robot_, *scene_, *optimizer_, first, 2, b, nullptr);
  const TrajectoryPrior resumed =
      evolve(*poor_, robot_, *scene_, *optimizer_, s, 1, b, nullptr);  // other thread count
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
