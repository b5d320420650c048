// Online Evolution settings (config/evolution*.yaml): talon::learn::loadEvolutionSettings.
// It lives in src/train/evolution.cc, in the LibTorch-linked train library; that file itself
// does not include LibTorch, so this harness compiles it directly and satisfies its one call
// into the LibTorch translation unit (updatePrior, never reached by loading) with a stub
// (support/trainer_stub.cc). Settings that load must give a schedule for any round.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/train/evolution.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "evolution.yaml");
  try {
    const talon::learn::EvolutionSettings s = talon::learn::loadEvolutionSettings(path);
    for (int t : {0, 1, s.schedule_rounds / 2, s.schedule_rounds, 1000000}) {
      talon::fuzz::require(s.candidatesAt(t) >= 1, "evolution schedule with K_t < 1");
      (void)s.sigmaAt(t);
    }
  } catch (const talon::InputError&) {
  }
  return 0;
}
