// HDF5 datasets (models/offline-dataset.h5, the evolution replay buffer):
// talon::learn::TrajectoryDataset::load. What loads must be consistent: one row per sample in
// every array, 6 condition columns, z0 and u_star of the same width; its hash is computed. An
// input refused only for its checksum attribute is loaded again with it corrected.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/learn/dataset.h"

// TALON_FUZZ_FORGE=1: also re-seal each mutated file so that it reaches libhdf5. A file that is
// corrupt (flipped, truncated) but not forged stops at the seal; a forged one tests libhdf5's
// own robustness to crafted files, which it does not have (docs/RELIABILITY.md). The default,
// and the recorded 10-minute run, is the corrupt-file threat.
bool forge = false;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // HDF5 prints its error stack for every refused file; the loader reports through InputError.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const char* v = std::getenv("TALON_FUZZ_FORGE");
  forge = v != nullptr && std::string(v) == "1";
  return 0;
}

// Loads per input: the input, then after each corrected checksum (file seal, attribute, seal).
constexpr int kAttempts = 4;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // With TALON_FUZZ_FORGE=1, further tries with the file seal and the checksum attribute made
  // to match.
  talon::fuzz::loadResealing(
      data, size, "dataset.h5", kAttempts, forge, [](const std::string& path) {
        const talon::learn::TrajectoryDataset d = talon::learn::TrajectoryDataset::load(path);
        const auto n = d.c.rows();
        talon::fuzz::require(d.c.cols() == 6, "dataset loaded with c not N x 6");
        talon::fuzz::require(d.z0.rows() == n && d.u_star.rows() == n && d.objective.size() == n &&
                                 d.iterations.size() == n,
                             "dataset loaded with arrays of different lengths");
        talon::fuzz::require(d.z0.cols() == d.u_star.cols(),
                             "dataset loaded with z0, u_star widths differ");
        (void)d.hash();
      });
  return 0;
}
