#include "talon/experiments/rollout_list.h"

#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/core/parse.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/report.h"

namespace talon::experiments {

std::vector<RolloutJob> readRolloutList(const std::string& path, std::uint64_t default_seed,
                                        const std::vector<NamedPath>& call_inputs) {
  std::istringstream in(readFile(path));
  std::vector<RolloutJob> jobs;
  std::vector<int> lines;  // the list's line of each job
  std::set<std::string> outputs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    RolloutJob job;
    job.seed = default_seed;
    if (!(ls >> job.trajectory) || job.trajectory[0] == '#') continue;  // blank or comment
    std::string seed_text;
    if (ls >> seed_text)
      job.seed = parseUnsigned(seed_text, fmt::format("{}:{}: seed", path, number));
    if (!(ls >> job.out)) job.out = job.trajectory + ".outcome.json";
    std::string extra;
    if (ls >> extra)
      throw InputError(fmt::format(
          "{}:{}: unexpected '{}' (a line is 'trajectory [seed [outcome]]')", path, number, extra));
    if (!outputs.insert(std::filesystem::absolute(job.out).lexically_normal().string()).second)
      throw InputError(fmt::format("{}:{}: outcome file {} is already written by an earlier line",
                                   path, number, job.out));
    checkWritable(job.out);
    jobs.push_back(job);
    lines.push_back(number);
  }
  if (jobs.empty()) throw InputError(path + ": no trajectories listed");
  // No outcome may replace the list, a listed trajectory, another line's outcome, nor any file
  // the call reads (its settings and models).
  std::vector<NamedPath> written, read = call_inputs;
  read.push_back({"--batch", path});
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    written.push_back({fmt::format("{}: outcome of line {}", path, lines[i]), jobs[i].out});
    read.push_back({fmt::format("(trajectory of line {})", lines[i]), jobs[i].trajectory});
  }
  refuseOverlappingFiles(written, read);
  return jobs;
}

RolloutListResult flyRolloutList(const deploy::Session& session,
                                 const std::vector<RolloutJob>& jobs, int threads,
                                 const std::function<void(int, int)>& progress) {
  session.simulator();  // compiled once, before the threads start
  RolloutListResult result;
  result.rollouts = static_cast<int>(jobs.size());
  std::atomic<int> done{0}, complete{0};
  std::mutex mutex;
  parallelFor(
      result.rollouts, threads, [] { return 0; },
      [&](int, int i) {
        try {
          const planner::TrajectoryFile f = session.read(jobs[i].trajectory);
          const sim::Outcome out = session.fly(f.condition, f.z, jobs[i].seed);
          writeFileAtomic(jobs[i].out,
                          sim::outcomeJson(out, jobs[i].trajectory, jobs[i].seed,
                                           planner::trajectoryChecksum(f.condition, f.z))
                                  .dump(1) +
                              "\n");
          complete += out.complete();
        } catch (const InputError& e) {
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
