#include "talon/core/parse.h"

#include <algorithm>

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "talon/core/error.h"

namespace talon {

namespace {
std::string trimmed(const std::string& text) {
  const std::size_t a = text.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = text.find_last_not_of(" \t");
  return text.substr(a, b - a + 1);
}

bool digit(char c) {
  return c >= '0' && c <= '9';
}

// Scans [sign] digits ['.' digits] [('e'|'E') [sign] digits] over the whole of @p s.
bool scanDecimal(const std::string& s, bool allow_fraction) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < s.size() && digit(s[i]))
    ++i, ++digits;
  if (allow_fraction && i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && digit(s[i]))
      ++i, ++digits;
  }
  if (digits == 0) return false;
  if (allow_fraction && i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exponent = 0;
    while (i < s.size() && digit(s[i]))
      ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == s.size();
}
}  // namespace

bool isDecimalNumber(const std::string& text) {
  return scanDecimal(trimmed(text), true);
}

bool isDecimalInteger(const std::string& text) {
  return scanDecimal(trimmed(text), false);
}

namespace {
// One number as given (an option's value, a metadata entry, a list's field after the list has
// trimmed it): blanks around it are refused, so " 3" is no more a number than "3x".
bool hasBlanks(const std::string& text) {
  return trimmed(text).size() != text.size();
}
}  // namespace

double parseReal(const std::string& text, const std::string& what) {
  const std::string& s = text;
  if (hasBlanks(s) || !scanDecimal(s, true))
    throw InputError(fmt::format("{}: '{}' is not a decimal number", what, text));
  errno = 0;
  const double value = std::strtod(s.c_str(), nullptr);
  if (errno == ERANGE || !std::isfinite(value))
    throw InputError(fmt::format("{}: '{}' is out of the range of finite numbers", what, text));
  return value;
}

double parseReal(const std::string& text, const std::string& what, double lo, double hi) {
  const double value = parseReal(text, what);
  if (value < lo || value > hi)
    throw InputError(fmt::format("{}: {} is out of range [{:g}, {:g}]", what, text, lo, hi));
  return value;
}

std::int64_t parseInteger(const std::string& text, const std::string& what, std::int64_t lo,
                          std::int64_t hi) {
  const std::string& s = text;
  // An integer is digits with at most a minus sign: "+3" is refused as " 3" is.
  if (hasBlanks(s) || !scanDecimal(s, false) || s[0] == '+')
    throw InputError(fmt::format("{}: '{}' is not a decimal integer", what, text));
  errno = 0;
  const long long value = std::strtoll(s.c_str(), nullptr, 10);
  if (errno == ERANGE || value < lo || value > hi)
    throw InputError(fmt::format("{}: {} is out of range [{}, {}]", what, text, lo, hi));
  return value;
}

std::uint64_t parseUnsigned(const std::string& text, const std::string& what) {
  const std::string& s = text;
  if (hasBlanks(s) || !scanDecimal(s, false) || s[0] == '-' || s[0] == '+')
    throw InputError(fmt::format("{}: '{}' is not a non-negative decimal integer", what, text));
  errno = 0;
  const unsigned long long value = std::strtoull(s.c_str(), nullptr, 10);
  if (errno == ERANGE)
    throw InputError(fmt::format("{}: {} is out of range [0, 2^64)", what, text));
  return value;
}

std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string field =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!isDecimalNumber(field))
      throw InputError(
          fmt::format("{}: '{}' is not a decimal number (expected {} comma-separated numbers)",
                      what, field, count));
    values.push_back(parseReal(trimmed(field), what));
    if (comma == std::string::npos) break;
    start = comma + 1;
    if (static_cast<int>(values.size()) > count) break;
  }
  if (static_cast<int>(values.size()) != count)
    throw InputError(fmt::format(
        "{}: expected {} comma-separated numbers, got {}{}", what, count,
        values.size() > static_cast<std::size_t>(count) ? "more" : std::to_string(values.size()),
        text.size() <= 200 ? " ('" + text + "')" : ""));
  return values;
}

Vec3 parseVec3(const std::string& text, const std::string& what) {
  const std::vector<double> v = parseNumbers(text, 3, what);
  return Vec3(v[0], v[1], v[2]);
}

std::vector<int> parseIntegerList(const std::string& text, const std::string& what, int lo,
                                  int hi) {
  if (text.empty() || text.front() == ',' || text.back() == ',' ||
      text.find(",,") != std::string::npos)
    throw InputError(what + ": an empty entry in '" + text + "'");
  std::vector<int> values;
  for (const std::string& c : splitList(text)) {
    const int n = static_cast<int>(parseInteger(trimmed(c), what, lo, hi));
    if (std::find(values.begin(), values.end(), n) != values.end())
      throw InputError(what + ": " + c + " is given twice");
    values.push_back(n);
  }
  return values;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::size_t a = 0;
  while (a <= text.size()) {
    const std::size_t b = std::min(text.find(',', a), text.size());
    if (b > a) items.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  return items;
}

std::string shellQuoted(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789-_./,=:+@%") == std::string::npos)
    return a;
  std::string q = "'";
  for (char c : a)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace talon
