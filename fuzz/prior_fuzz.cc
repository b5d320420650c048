// Trajectory prior models (models/prior-*.safetensors, one file): talon::learn::TrajectoryPrior::
// load through the PriorInitializer of `talon plan --init prior`, which also checks the model
// against the optimizer's z layout. A model that is accepted must then initialize a condition
// with a z of the layout's size. An input refused only for its checksum is loaded a second
// time with the checksum corrected (support/fuzz_input.h), so mutations of the metadata, the
// weights and the normalization reach the model checks.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/learn/prior.h"
#include "talon/opt/settings.h"
#include "talon/planner/initializer.h"

namespace {
talon::traj::ZLayout layout;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  layout = talon::opt::loadOptimizerSettings(talon::opt::defaultOptimizerPath()).layout();
  return 0;
}

// Loads per input: the input, then after each corrected checksum (file seal, attribute, seal).
constexpr int kAttempts = 4;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  talon::fuzz::loadResealing(
      data, size, "prior.safetensors", kAttempts, true, [](const std::string& path) {
        const talon::planner::PriorInitializer init(path, layout);
        const talon::planner::InitResult r = init.initialize(
            talon::scene::Condition::fromVector(talon::Vec6(-1.5, 0.2, 0.5, 1.5, -0.3, 0.4)));
        talon::fuzz::require(!r.ok || r.z.size() == layout.size(),
                             "prior gave a z of the wrong size");
      });
  return 0;
}
