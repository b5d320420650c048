/// @file
/// The one thread pool of Talon's batch work (datasets, evaluations, evolution rounds,
/// rollouts): indices are handed out dynamically, each thread owns a workspace it makes
/// itself (e.g. a WholeBodyProblem), and results written by index do not depend on the thread
/// count.
#pragma once

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace talon {

/// Threads to use: @p jobs if positive, else every core.
inline int threadCount(int jobs) {
  return jobs > 0 ? jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls body(state, i) for every i in [0, n) on @p threads threads, where each thread's
/// `state` is made once by make_state(). Returns when all are done.
template <class MakeState, class Body>
void parallelFor(int n, int threads, MakeState make_state, Body body) {
  std::atomic<int> next{0};
  auto worker = [&] {
    auto state = make_state();
    for (int i = next++; i < n; i = next++)
      body(state, i);
  };
  const int count = std::clamp(threads, 1, std::max(1, n));
  if (count == 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < count; ++t)
    pool.emplace_back(worker);
  for (auto& t : pool)
    t.join();
}

}  // namespace talon
