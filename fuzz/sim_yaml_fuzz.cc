// Simulator settings (config/sim.yaml): talon::sim::loadSimSettings.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/sim/settings.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "sim.yaml");
  try {
    (void)talon::sim::loadSimSettings(path);
  } catch (const talon::InputError&) {
  }
  return 0;
}
