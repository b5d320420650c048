// Outcome files (`talon simulate --out`, JSON): talon::sim::readOutcomeFile, which `talon view
// --outcome` uses. What is accepted must be what the viewer then reads: an object whose
// contact, lift and complete (when present) are booleans and failure and detail strings.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/sim/report.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "outcome.json");
  try {
    const nlohmann::json o = talon::sim::readOutcomeFile(path);
    talon::fuzz::require(o.is_object(), "outcome accepted that is not an object");
    for (const char* key : {"contact", "lift", "complete"})
      talon::fuzz::require(!o.contains(key) || o[key].is_boolean(),
                           "outcome accepted with a label that is not a boolean");
    for (const char* key : {"failure", "detail"})
      talon::fuzz::require(!o.contains(key) || o[key].is_string(),
                           "outcome accepted with a failure or detail that is not a string");
  } catch (const talon::InputError&) {
  }
  return 0;
}
