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
  std::string bytes(reinterpret_cast<const char*>(data), size);
  // Further tries with the checksum made to match, to reach the model checks behind it.
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const std::string path = talon::fuzz::writeInput(
        reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), "prior.safetensors");
    try {
      const talon::planner::PriorInitializer init(path, layout);
      const talon::planner::InitResult r = init.initialize(
          talon::scene::Condition::fromVector(talon::Vec6(-1.5, 0.2, 0.5, 1.5, -0.3, 0.4)));
      talon::fuzz::require(!r.ok || r.z.size() == layout.size(),
                           "prior gave a z of the wrong size");
      return 0;
    } catch (const talon::InputError& e) {
      if (!talon::fuzz::fixChecksum(&bytes, e.what())) return 0;
    }
  }
  return 0;
}
