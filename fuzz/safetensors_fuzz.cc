// safetensors files (the container of the models): talon::learn::SafeTensors::load. What loads
// must be consistent: every tensor holds exactly as many values as its shape says.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/learn/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "model.safetensors");
  try {
    const talon::learn::SafeTensors st = talon::learn::SafeTensors::load(path);
    for (const auto& [name, t] : st.tensors) {
      // The element count in wide arithmetic: a loader that accepts an overflowing shape
      // fails this too.
      unsigned __int128 count = 1;
      bool overflow = false;
      for (long d : t.shape) {
        talon::fuzz::require(d >= 0, "loaded tensor with a negative dimension");
        count *= static_cast<unsigned __int128>(d);
        if (count > (static_cast<unsigned __int128>(1) << 64)) overflow = true;
      }
      talon::fuzz::require(!overflow && count == t.values.size(),
                           "loaded tensor whose value count differs from its shape");
      if (t.shape.size() == 1 || t.shape.size() == 2) {
        const talon::MatX m = t.matrix();
        talon::fuzz::require(static_cast<std::size_t>(m.size()) == t.values.size(),
                             "tensor matrix of the wrong size");
      }
    }
  } catch (const talon::InputError&) {
  }
  return 0;
}
