/// @file
/// The one thread pool of Talon's batch work (datasets, evaluations, evolution rounds,
/// rollouts): indices are handed out dynamically, each thread owns a workspace it makes
/// itself (e.g. an opt::Workspace), and results written by index do not depend on the thread
/// count.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace talon {

/// Threads to use: @p jobs if positive, else every core.
inline int threadCount(int jobs) {
  return jobs > 0 ? jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Counts the finished items of a parallelFor and reports (done, total) to a progress callback
/// (may be empty), one call at a time.
class ProgressTicker {
 public:
  ProgressTicker(int total, std::function<void(int, int)> progress)
      : total_(total), progress_(std::move(progress)) {}
  /// One more item is done (thread-safe).
  void tick() {
    const int d = ++done_;
    if (!progress_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    progress_(d, total_);
  }

 private:
  int total_;
  std::function<void(int, int)> progress_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
};

/// Calls body(state, i) for every i in [0, n) on @p threads threads, where each thread's
/// `state` is made once by make_state(). Returns when all are done. The first exception thrown
/// by a body stops the remaining work and is rethrown here (never std::terminate).
template <class MakeState, class Body>
void parallelFor(int n, int threads, MakeState make_state, Body body) {
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    try {
      auto state = make_state();
      for (int i = next++; i < n; i = next++)
        body(state, i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = n;
    }
  };
  const int count = std::clamp(threads, 1, std::max(1, n));
  if (count == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < count; ++t)
      pool.emplace_back(worker);
    for (auto& t : pool)
      t.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace talon
