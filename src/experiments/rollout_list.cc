#include "talon/experiments/rollout_list.h"

#include <fmt/format.h>

#include <atomic>
#include <mutex>
#include <sstream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/report.h"

namespace talon::experiments {

std::vector<RolloutJob> readRolloutList(const std::string& path, std::uint64_t default_seed) {
  std::istringstream in(readFile(path));
  std::vector<RolloutJob> jobs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    RolloutJob job;
    job.seed = default_seed;
    ls >> job.trajectory;
    std::string seed_text;
    if (ls >> seed_text) {
      try {
        job.seed = std::stoull(seed_text);
      } catch (const std::exception&) {
        throw InputError(
            fmt::format("{}:{}: seed '{}' is not a non-negative integer", path, number, seed_text));
      }
    }
    if (!(ls >> job.out)) job.out = job.trajectory + ".outcome.json";
    jobs.push_back(job);
  }
  if (jobs.empty()) throw InputError(path + ": no trajectories listed");
  return jobs;
}

RolloutListResult flyRolloutList(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                                 const std::vector<RolloutJob>& jobs, int threads,
                                 const std::function<void(int, int)>& progress) {
  RolloutListResult result;
  result.rollouts = static_cast<int>(jobs.size());
  std::atomic<int> done{0}, complete{0};
  std::mutex mutex;
  parallelFor(
      result.rollouts, threads, [] { return 0; },
      [&](int, int i) {
        try {
          const planner::TrajectoryFile f =
              planner::readTrajectoryFile(jobs[i].trajectory, pipeline);
          const sim::Outcome out = simulator.run(f.reference, jobs[i].seed);
          writeFileAtomic(jobs[i].out,
                          sim::outcomeJson(out, jobs[i].trajectory, jobs[i].seed).dump(1) + "\n");
          complete += out.complete;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          result.errors.push_back(e.what());
        }
        const int d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, result.rollouts);
        }
      });
  result.complete = complete;
  return result;
}

}  // namespace talon::experiments
