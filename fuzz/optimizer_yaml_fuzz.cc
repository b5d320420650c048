// Optimizer settings and calibration (config/optimizer.yaml):
// talon::opt::loadOptimizerSettings. Settings that load must give a valid z layout.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/opt/settings.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "optimizer.yaml");
  try {
    const talon::opt::OptimizerSettings s = talon::opt::loadOptimizerSettings(path);
    const talon::traj::ZLayout layout = s.layout();
    talon::fuzz::require(layout.size() > 0, "optimizer settings with an empty z layout");
  } catch (const talon::InputError&) {
  }
  return 0;
}
