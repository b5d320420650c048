// Trajectory files (JSON, "format": "talon-trajectory"): talon::planner::readTrajectoryFile,
// which `talon simulate` uses (it rebuilds the trajectory from condition + z and compares the
// stored samples), and the FileInitializer of `talon plan --init FILE` (z of any JSON with a
// "z" array). The pipeline is built once from the shipped configuration.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/planner/initializer.h"
#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"

namespace {
const talon::planner::Pipeline* pipeline = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static const talon::planner::Pipeline shipped = talon::planner::Pipeline::load();
  pipeline = &shipped;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "trajectory.json");
  const talon::traj::ZLayout layout = pipeline->layout();
  try {
    const talon::planner::TrajectoryFile f = talon::planner::readTrajectoryFile(path, *pipeline);
    talon::fuzz::require(f.z.size() == layout.size(), "trajectory file read with a wrong z size");
  } catch (const talon::InputError&) {
  }
  try {
    const talon::planner::FileInitializer init(path, layout);
    const talon::planner::InitResult r = init.initialize(
        talon::scene::Condition::fromVector(talon::Vec6(-1.5, 0.2, 0.5, 1.5, -0.3, 0.4)));
    talon::fuzz::require(!r.ok || r.z.size() == layout.size(),
                         "file initializer with a wrong z size");
  } catch (const talon::InputError&) {
  }
  return 0;
}
