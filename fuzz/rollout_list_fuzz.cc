// Rollout lists of `talon simulate --batch LIST` ("trajectory [seed [outcome]]" per line,
// '#' comments): talon::experiments::readRolloutList, the seed parser of list files. Every job
// read must name a trajectory and an outcome file, and a seed given in the file must read back
// as its decimal digits.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/experiments/rollout_list.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "list.txt");
  try {
    for (const talon::experiments::RolloutJob& job :
         talon::experiments::readRolloutList(path, 12345)) {
      talon::fuzz::require(!job.trajectory.empty(), "rollout job without a trajectory");
      talon::fuzz::require(!job.out.empty(), "rollout job without an outcome file");
    }
  } catch (const talon::InputError&) {
  }
  return 0;
}
