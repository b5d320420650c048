#include "talon/core/checksum.h"

#include <fmt/format.h>

namespace talon {

void Checksum::add(const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i)
    h_ = (h_ ^ bytes[i]) * 1099511628211ull;
}

void Checksum::add(std::string_view text) {
  const std::uint64_t n = text.size();
  add(&n, sizeof n);
  add(text.data(), text.size());
}

std::string Checksum::hex() const {
  return fmt::format("fnv1a64:{:016x}", h_);
}

}  // namespace talon
