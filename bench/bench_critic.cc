// Benchmarks of the critic at run time: the ensemble of three 90-64-32-3 members (score only,
// and score with dE/dPsi), the feature map Psi with its one-solve pullback to dE/dz, and one
// evaluation of the optimizer's objective with its gradient under the prescribed (PVO) and the
// learned (EAC, the shipped critic) grasping cost.
// Run: build/bin/talon_bench_critic
#include <benchmark/benchmark.h>

#include "talon/core/rng.h"
#include "talon/critic/critic.h"
#include "talon/critic/features.h"
#include "talon/critic/grasp_cost.h"
#include "talon/planner/pipeline.h"

namespace {

using namespace talon;

critic::Critic randomCritic() {
  Rng rng(1);
  const std::vector<int> sizes{90, 64, 32, 3};
  std::vector<critic::CriticNet> nets;
  for (int m = 0; m < 3; ++m) {
    std::vector<critic::CriticLayer> layers;
    for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
      critic::CriticLayer l;
      l.weight = MatX::NullaryExpr(sizes[i + 1], sizes[i], [&] { return 0.2 * rng.normal(); });
      l.bias = VecX::NullaryExpr(sizes[i + 1], [&] { return 0.1 * rng.normal(); });
      if (i + 2 < sizes.size()) {
        l.norm_gain = VecX::Ones(sizes[i + 1]);
        l.norm_bias = VecX::Zero(sizes[i + 1]);
      }
      layers.push_back(l);
    }
    nets.emplace_back(layers);
  }
  return critic::Critic(nets, VecX::Zero(90), VecX::Ones(90), critic::FeatureSettings{});
}

void BM_CriticScore(benchmark::State& state) {
  const critic::Critic c = randomCritic();
  Rng rng(2);
  const VecX psi = rng.normalVector(90);
  const critic::ScoreSettings s;
  for (auto _ : state)
    benchmark::DoNotOptimize(c.evaluate(psi, s, false).score);
}
BENCHMARK(BM_CriticScore);

void BM_CriticScoreWithInputGradient(benchmark::State& state) {
  const critic::Critic c = randomCritic();
  Rng rng(2);
  const VecX psi = rng.normalVector(90);
  const critic::ScoreSettings s;
  for (auto _ : state)
    benchmark::DoNotOptimize(c.evaluate(psi, s, true).energy_gradient.data());
}
BENCHMARK(BM_CriticScoreWithInputGradient);

// Psi(c, z) of a planned trajectory and the pullback of a feature gradient to dE/dz.
void BM_FeaturesAndPullback(benchmark::State& state) {
  const planner::Pipeline pipeline = planner::Pipeline::load();
  const scene::Condition c = pipeline.sampleCondition(7, 0);
  const planner::PlanResult plan = pipeline.plan(c, *pipeline.heuristic(), nullptr, {false});
  const critic::FeatureMap map(critic::FeatureSettings{}, pipeline.layout(), pipeline.robot(),
                               pipeline.scene());
  traj::MincoS3 minco;
  Rng rng(3);
  const VecX g = rng.normalVector(map.size());
  for (auto _ : state) {
    pipeline.model().buildTrajectory(c, plan.optimization.z, &minco);
    benchmark::DoNotOptimize(map.compute(c, plan.optimization.z, &minco).data());
    benchmark::DoNotOptimize(map.pullback(plan.optimization.z, &minco, g).data());
  }
}
BENCHMARK(BM_FeaturesAndPullback);

// J and dJ/dx at an optimized point; arg 0: PVO terms, 1: the EAC grasping cost.
void BM_ObjectiveWithGradient(benchmark::State& state) {
  const planner::Pipeline base = planner::Pipeline::load();
  const scene::Condition c = base.sampleCondition(7, 0);
  const planner::PlanResult plan = base.plan(c, *base.heuristic(), nullptr, {false});
  const planner::Pipeline pipeline =
      state.range(0) == 1 ? base.withGraspCost(critic::loadEacGraspCost(
                                critic::defaultCriticModelPath(), critic::defaultCriticPath(),
                                base.layout(), base.robot(), base.scene()))
                          : base;
  const opt::ProblemModel& model = pipeline.model();
  opt::Workspace ws = pipeline.makeWorkspace();
  const VecX x = model.variablesFromZ(plan.optimization.z);
  VecX grad;
  for (auto _ : state)
    benchmark::DoNotOptimize(model.evaluate(c, x, &grad, ws));
  state.SetLabel(state.range(0) == 1 ? "eac" : "pvo");
}
BENCHMARK(BM_ObjectiveWithGradient)->Arg(0)->Arg(1);

}  // namespace
