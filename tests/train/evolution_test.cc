#include "talon/train/evolution.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include "talon/core/error.h"

#include "talon/core/rng.h"
#include "talon/init/heuristic.h"
#include "talon/opt/optimizer.h"
#include "talon/train/trainer.h"
#include "temp_dir.h"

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
    train::PriorTrainSettings s;
    s.hidden = {64, 64};
    s.max_epochs = 60;
    s.learning_rate = 1e-3;
    s.batch_size = 32;
    poor_ = new TrajectoryPrior(train::trainPrior(c, z, traj::ZLayout{}, s, nullptr));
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
  std::vector<train::RoundStats> history;
  train::evolve(*poor_, *pipeline_, s, 2, "", &history);
  ASSERT_GE(history.size(), 6u);
  const double first = history.front().nominal_mean_objective;
  double last = 0.0;
  for (std::size_t i = history.size() - 2; i < history.size(); ++i)
    last += history[i].nominal_mean_objective / 2;
  EXPECT_LT(last, first) << "nominal mean J " << first << " -> " << last;
}

// Stops a run from the report callback (called after the round's checkpoint is written).
struct Interrupted {};

void expectSameWeights(const TrajectoryPrior& a, const TrajectoryPrior& b) {
  ASSERT_EQ(a.mlp().layers().size(), b.mlp().layers().size());
  for (std::size_t i = 0; i < a.mlp().layers().size(); ++i) {
    EXPECT_EQ(a.mlp().layers()[i].weight, b.mlp().layers()[i].weight) << "layer " << i;  // bitwise
    EXPECT_EQ(a.mlp().layers()[i].bias, b.mlp().layers()[i].bias) << "layer " << i;
  }
}

// A run stopped after round @p rounds in @p dir.
void interruptedRun(const TrajectoryPrior& start, const planner::Pipeline& pipeline,
                    const EvolutionSettings& s, const std::string& dir, int rounds) {
  int seen = 0;
  EXPECT_THROW(train::evolve(start, pipeline, s, 2, dir, nullptr,
                             [&](const train::RoundStats&) {
                               if (++seen == rounds) throw Interrupted{};
                             }),
               Interrupted);
}

// The execution gate: one that accepts everything is asked once per condition with a retained
// candidate and leaves the evolution unchanged bit for bit; one that accepts nothing ends the run
// with an error instead of looping; in recovery mode only conditions whose passing nominal is
// rejected give targets, from an alternative (never the nominal).
TEST_F(EvolutionTest, ExecutionGateSelectsTheLowestAcceptedCandidate) {
  EvolutionSettings s = small();
  s.selected_target = 24;
  std::vector<train::RoundStats> plain_history, gated_history;
  const TrajectoryPrior plain = train::evolve(*poor_, *pipeline_, s, 2, "", &plain_history);
  ExecutionGate all;
  all.name = "all";
  all.accept = [](const scene::Condition&, const VecX&, std::uint64_t) { return true; };
  const TrajectoryPrior gated =
      train::evolve(*poor_, *pipeline_, s, 2, "", &gated_history, {}, {}, false, all);
  expectSameWeights(plain, gated);
  ASSERT_EQ(plain_history.size(), gated_history.size());
  for (const train::RoundStats& r : gated_history)
    EXPECT_EQ(r.gate_calls, r.selected);

  ExecutionGate none = all;
  none.accept = [](const scene::Condition&, const VecX&, std::uint64_t) { return false; };
  EXPECT_THROW(train::evolve(*poor_, *pipeline_, s, 2, "", nullptr, {}, {}, false, none),
               InputError);

  // Recovery: the nominal (stream % 64 == 0) is always rejected, alternatives accepted.
  ExecutionGate recover = all;
  recover.recovery_only = true;
  std::atomic<int> nominal_asked{0}, alternative_asked{0};
  recover.accept = [&](const scene::Condition&, const VecX&, std::uint64_t stream) {
    if (stream % 64 == 0) {
      ++nominal_asked;
      return false;
    }
    ++alternative_asked;
    return true;
  };
  std::vector<train::RoundStats> rec_history;
  train::evolve(*poor_, *pipeline_, s, 2, "", &rec_history, {}, {}, false, recover);
  int selected = 0, calls = 0;
  for (const train::RoundStats& r : rec_history) {
    selected += r.selected;
    calls += r.gate_calls;
    EXPECT_EQ(r.gate_nominal_rate, 0.0);
  }
  EXPECT_GE(selected, 24);
  EXPECT_EQ(alternative_asked.load(), selected);  // the first alternative asked is accepted
  EXPECT_EQ(calls, nominal_asked.load() + alternative_asked.load());
  EXPECT_GE(nominal_asked.load(), selected);
}

TEST_F(EvolutionTest, ResumedRunEqualsUninterruptedRun) {
  const test::TempDir a, b;
  EvolutionSettings s = small();
  s.selected_target = 36;
  std::vector<train::RoundStats> whole_history, resumed_history;
  const TrajectoryPrior whole = train::evolve(*poor_, *pipeline_, s, 2, a.path(), &whole_history);
  interruptedRun(*poor_, *pipeline_, s, b.path(), 1);
  const TrajectoryPrior resumed =
      train::evolve(*poor_, *pipeline_, s, 1, b.path(), &resumed_history);  // other thread count
  expectSameWeights(whole, resumed);
  EXPECT_EQ(whole_history.size(), resumed_history.size());
  // Only the manifest and the last round's two files remain.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(b.path()))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 3);
}

// With a buffer smaller than one round's selections, progress is the number selected, not the
// buffer size: the resumed run does as many rounds as the uninterrupted one.
TEST_F(EvolutionTest, CappedBufferResumesToTheSameRoundCount) {
  const test::TempDir a, b;
  EvolutionSettings s = small();
  s.selected_target = 30;
  s.buffer_capacity = 5;
  s.update_steps = 5;
  std::vector<train::RoundStats> whole_history, resumed_history;
  const TrajectoryPrior whole = train::evolve(*poor_, *pipeline_, s, 2, a.path(), &whole_history);
  ASSERT_GE(whole_history.size(), 3u);
  interruptedRun(*poor_, *pipeline_, s, b.path(), 2);
  const TrajectoryPrior resumed =
      train::evolve(*poor_, *pipeline_, s, 2, b.path(), &resumed_history);
  EXPECT_EQ(resumed_history.size(), whole_history.size());
  EXPECT_EQ(resumed_history.back().total_selected, whole_history.back().total_selected);
  expectSameWeights(whole, resumed);
}

// A checkpoint made with another target, seed or starting model is refused, unless the run is
// asked to start over.
TEST_F(EvolutionTest, RefusesACheckpointOfOtherInputs) {
  const test::TempDir dir;
  EvolutionSettings s = small();
  s.selected_target = 24;
  s.update_steps = 5;
  interruptedRun(*poor_, *pipeline_, s, dir.path(), 1);
  EvolutionSettings other_target = s;
  other_target.selected_target = 36;
  EvolutionSettings other_seed = s;
  other_seed.seed = 4;
  for (const EvolutionSettings& o : {other_target, other_seed}) {
    try {
      train::evolve(*poor_, *pipeline_, o, 2, dir.path(), nullptr);
      ADD_FAILURE() << "a checkpoint of other settings was resumed";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint of another run"), std::string::npos)
          << e.what();
    }
  }
  TrajectoryPrior other_model = *poor_;
  other_model.metadata()["seed"] = "x";  // metadata only: same weights, same inputs
  EXPECT_NO_THROW(interruptedRun(other_model, *pipeline_, s, dir.path(), 1));
  // Start over: the old checkpoint is discarded.
  std::vector<train::RoundStats> history;
  train::evolve(*poor_, *pipeline_, other_target, 2, dir.path(), &history, {}, {}, true);
  EXPECT_EQ(history.front().round, 0);
}

}  // namespace
}  // namespace talon::learn
