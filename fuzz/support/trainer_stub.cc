// Link stub for the evolution-settings harness: src/train/evolution.cc calls updatePrior (in
// the LibTorch translation unit trainer.cc) during a run, never while loading settings. Reaching
// it from a harness would be a harness bug, so it aborts.
#include <cstdio>
#include <cstdlib>

#include "talon/train/trainer.h"

namespace talon::train {

learn::TrajectoryPrior updatePrior(const learn::TrajectoryPrior&, const MatX&, const MatX&, int,
                                   int, double, double, double, std::uint64_t, int) {
  std::fprintf(stderr, "fuzz: updatePrior (LibTorch) is not linked into the harnesses\n");
  std::abort();
}

}  // namespace talon::train
