/// @file
/// `talon simulate --batch LIST`: a text file naming trajectory files to fly, one per line
/// ("trajectory [seed [outcome]]", '#' comments), flown in parallel; each outcome is written
/// to its own file (default: TRAJECTORY.outcome.json).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "talon/core/file_io.h"

#include "talon/deploy/session.h"

namespace talon::experiments {

/// One line of the list.
struct RolloutJob {
  std::string trajectory;  ///< trajectory file
  std::uint64_t seed = 0;  ///< scene randomization seed
  std::string out;         ///< outcome file
};

/// Reads a list; lines without a seed get @p default_seed. No outcome may be the list, a listed
/// trajectory, another line's outcome or any of @p call_inputs (the call's settings and model
/// files, given or default). Throws InputError naming the line.
std::vector<RolloutJob> readRolloutList(const std::string& path, std::uint64_t default_seed,
                                        const std::vector<NamedPath>& call_inputs = {});

/// What flying a list did.
struct RolloutListResult {
  int rollouts = 0;                 ///< jobs
  int complete = 0;                 ///< complete successes
  std::vector<std::string> errors;  ///< trajectories that could not be read or written
};

/// Flies every job on @p threads threads and writes its outcome file; @p progress (may be
/// empty) gets (done, total).
RolloutListResult flyRolloutList(const deploy::Session& session,
                                 const std::vector<RolloutJob>& jobs, int threads,
                                 const std::function<void(int, int)>& progress = {});

}  // namespace talon::experiments
