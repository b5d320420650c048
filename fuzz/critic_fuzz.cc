// Critic models (models/critic.safetensors): talon::critic::Critic::load, which `talon plan
// --deploy --critic FILE`, the learned grasping cost and talon.Critic use. A critic that is
// accepted must score a feature vector of its input size with a finite score, a finite
// gradient of that size and a threshold it can give. An input refused only for its checksum is
// loaded again with the checksum corrected (support/fuzz_input.h), so forged shapes, ranges and
// metadata reach the checks behind it, as a crafted file with a valid checksum would.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/critic/critic.h"

// Loads per input: the input, then after each corrected checksum.
constexpr int kAttempts = 3;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  talon::fuzz::loadResealing(
      data, size, "critic.safetensors", kAttempts, true, [](const std::string& path) {
        const talon::critic::Critic critic = talon::critic::Critic::load(path);
        const int n = critic.inputSize();
        talon::fuzz::require(n > 0 && critic.featureStd().size() == n, "critic of no input size");
        talon::VecX psi(n);
        for (int i = 0; i < n; ++i)  // near the training mean, as a real plan's features are
          psi[i] = critic.featureMean()[i] + 0.5 * critic.featureStd()[i] * std::sin(1.0 + i);
        const talon::critic::ScoreSettings score;
        const talon::critic::CriticEvaluation e = critic.evaluate(psi, score, true);
        talon::fuzz::require(std::isfinite(e.score), "accepted critic gave a non-finite score");
        talon::fuzz::require(e.energy_gradient.size() == n && e.energy_gradient.allFinite(),
                             "accepted critic gave a non-finite gradient");
        try {
          talon::fuzz::require(std::isfinite(critic.threshold(score)),
                               "accepted critic with a non-finite threshold");
        } catch (const talon::InputError&) {  // uncalibrated under settings that need one
        }
      });
  return 0;
}
