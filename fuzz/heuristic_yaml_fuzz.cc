// Heuristic initializer settings (config/heuristic.yaml): talon::init::loadHeuristicSettings.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/init/heuristic.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "heuristic.yaml");
  try {
    (void)talon::init::loadHeuristicSettings(path);
  } catch (const talon::InputError&) {
  }
  return 0;
}
