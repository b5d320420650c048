// Benchmarks of the foundation's hot paths: MINCO forward + adjoint, flatness forward +
// backward, delta IK. Run: build/bin/talon_bench_foundation
#include <benchmark/benchmark.h>

#include "talon/core/rng.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/flatness.h"
#include "talon/traj/minco.h"

namespace {

using namespace talon;

void BM_MincoForwardAdjoint(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  Rng rng(1);
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  head.col(0) = rng.normalVector(6);
  tail.col(0) = rng.normalVector(6);
  Mat6X waypoints(6, m - 1);
  for (int i = 0; i + 1 < m; ++i)
    waypoints.col(i) = rng.normalVector(6);
  VecX durations = VecX::Constant(m, 0.7);
  traj::MincoS3 minco;
  minco.reset(head, tail, m);
  MatX6 grad_c(6 * m, 6);
  VecX grad_T(m);
  Mat6X grad_q(6, m - 1);
  VecX grad_dur(m);
  for (auto _ : state) {
    minco.generate(waypoints, durations);
    grad_c.setZero();
    grad_T.setZero();
    minco.addEnergyGradient(&grad_c, &grad_T);
    minco.propagateGradient(grad_c, grad_T, &grad_q, &grad_dur);
    benchmark::DoNotOptimize(grad_q.data());
    benchmark::DoNotOptimize(grad_dur.data());
  }
}
BENCHMARK(BM_MincoForwardAdjoint)->Arg(6)->Arg(12);
void BM_MincoForwardOnly(benchmark::State& state) {
  const int m = 6;
  Rng rng(1);
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  Mat6X waypoints(6, m - 1);
  for (int i = 0; i + 1 < m; ++i)
    waypoints.col(i) = rng.normalVector(6);
  VecX durations = VecX::Constant(m, 0.7);
  traj::MincoS3 minco;
  minco.reset(head, tail, m);
  for (auto _ : state) {
    minco.generate(waypoints, durations);
    benchmark::DoNotOptimize(minco.coefficients().data());
  }
}
BENCHMARK(BM_MincoForwardOnly);

void BM_FlatnessForwardBackward(benchmark::State& state) {
  const robot::FlatnessMap map(1.8, 9.81);
  Rng rng(2);
  constexpr int kSamples = 256;
  std::vector<Vec3> acc(kSamples), jerk(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    acc[i] = rng.normalVector(3) * 3.0;
    jerk[i] = rng.normalVector(3) * 10.0;
  }
  robot::FlatGradient grad;
  grad.thrust_acc = 0.3;
  grad.z_B = Vec3(0.1, -0.2, 0.3);
  grad.R_WB.col(0) = Vec3(0.2, 0.1, 0.0);
  grad.omega_B = Vec3(0.5, -0.4, 0.1);
  int i = 0;
  for (auto _ : state) {
    const robot::FlatState s = map.forward(acc[i], jerk[i]);
    Vec3 ga, gj;
    map.backward(s, grad, &ga, &gj);
    benchmark::DoNotOptimize(ga);
    benchmark::DoNotOptimize(gj);
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_FlatnessForwardBackward);

void BM_DeltaInverseKinematics(benchmark::State& state) {
  const robot::DeltaArm arm{robot::DeltaArmParams{}};
  Rng rng(3);
  constexpr int kPoints = 256;
  std::vector<Vec3> points(kPoints);
  for (auto& p : points)
    p = Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.22, -0.08));
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm.inverse(points[i]));
    i = (i + 1) % kPoints;
  }
}
BENCHMARK(BM_DeltaInverseKinematics);

}  // namespace
