// Benchmark of prior inference (6-256-512-256-36, the Eigen MLP). Run: build/bin/talon_bench_learn
#include <benchmark/benchmark.h>

#include "talon/core/rng.h"
#include "talon/learn/prior.h"

namespace {

using namespace talon;

learn::TrajectoryPrior randomPrior() {
  Rng rng(1);
  const std::vector<int> sizes{6, 256, 512, 256, 36};
  std::vector<learn::Layer> layers;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    learn::Layer l{MatX(sizes[i + 1], sizes[i]), VecX(sizes[i + 1])};
    for (Eigen::Index k = 0; k < l.weight.size(); ++k)
      l.weight.data()[k] = rng.normal() / std::sqrt(sizes[i]);
    for (Eigen::Index k = 0; k < l.bias.size(); ++k)
      l.bias[k] = 0.1 * rng.normal();
    layers.push_back(l);
  }
  learn::Normalization n;
  n.c_mean = VecX::Zero(6);
  n.c_std = VecX::Ones(6);
  n.u_mean = VecX::Zero(36);
  n.u_std = VecX::Ones(36);
  return learn::TrajectoryPrior(learn::Mlp(layers), n);
}

void BM_PriorInference(benchmark::State& state) {
  const learn::TrajectoryPrior prior = randomPrior();
  Rng rng(2);
  const VecX c = rng.normalVector(6);
  for (auto _ : state)
    benchmark::DoNotOptimize(prior.predict(c));
}
BENCHMARK(BM_PriorInference);

}  // namespace
