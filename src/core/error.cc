#include "talon/core/error.h"

#include <fmt/format.h>

namespace talon::detail {

void throwInternal(const char* condition, const char* file, int line, const std::string& message) {
  throw InternalError(fmt::format("{}:{}: {} ({})", file, line, message, condition));
}

}  // namespace talon::detail
