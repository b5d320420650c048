#include "talon/core/parse.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "talon/core/error.h"

namespace talon {

std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string field =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const char* begin = field.c_str();
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(begin, &end);
    while (end != nullptr && (*end == ' ' || *end == '\t'))
      ++end;
    if (field.find_first_not_of(" \t") == std::string::npos || end == begin || *end != '\0' ||
        errno == ERANGE)
      throw InputError(fmt::format("{}: '{}' is not a number (expected {} comma-separated numbers)",
                                   what, field, count));
    if (!std::isfinite(value))
      throw InputError(fmt::format("{}: '{}' is not a finite number", what, field));
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(values.size()) != count)
    throw InputError(fmt::format("{}: expected {} comma-separated numbers, got {} ('{}')", what,
                                 count, values.size(), text));
  return values;
}

Vec3 parseVec3(const std::string& text, const std::string& what) {
  const std::vector<double> v = parseNumbers(text, 3, what);
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace talon
