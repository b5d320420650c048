// Numbers given on the command line or in list files: talon::parseNumbers / parseVec3 /
// parseReal / parseInteger / parseUnsigned (include/talon/core/parse.h) and the talon CLI's
// parseCondition (apps/talon/cli_util.cc, compiled into this harness) and splitList. The input
// is one argument (cut at the first NUL byte, as argv would be). Whatever is accepted must
// keep the documented promise: the right count of finite numbers, integers in range, and
// integers that read back as the same decimal digits (no wrap-around, no hexadecimal).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli_util.h"
#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/core/parse.h"

namespace {

using talon::fuzz::require;

std::string trimmed(const std::string& text) {
  const std::size_t a = text.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return text.substr(a, text.find_last_not_of(" \t") - a + 1);
}

// The canonical decimal of an accepted integer text: sign (only '-' kept), no leading zeros.
std::string canonicalInteger(const std::string& text) {
  std::string s = trimmed(text);
  bool negative = false;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    negative = s[0] == '-';
    s.erase(0, 1);
  }
  const std::size_t nz = s.find_first_not_of('0');
  s = nz == std::string::npos ? "0" : s.substr(nz);
  return (negative && s != "0" ? "-" : "") + s;
}

bool allDigits(const std::string& s, std::size_t from) {
  if (from >= s.size()) return false;
  for (std::size_t i = from; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

template <class F>
void expectInputErrorOr(F&& f) {
  try {
    f();
  } catch (const talon::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  text = text.substr(0, text.find('\0'));

  for (int count : {1, 3, 6}) {
    expectInputErrorOr([&] {
      const std::vector<double> v = talon::parseNumbers(text, count, "--numbers");
      require(static_cast<int>(v.size()) == count, "parseNumbers: wrong count accepted");
      for (double x : v)
        require(std::isfinite(x), "parseNumbers: non-finite number accepted");
    });
  }
  expectInputErrorOr([&] {
    const talon::Vec3 v = talon::parseVec3(text, "--point");
    require(v.allFinite(), "parseVec3: non-finite number accepted");
  });
  expectInputErrorOr([&] {
    const talon::scene::Condition c = talon::cli::parseCondition(text, "--condition");
    require(c.vector().allFinite(), "parseCondition: non-finite number accepted");
  });
  for (const std::string& item : talon::splitList(text))
    require(!item.empty() && item.find(',') == std::string::npos, "splitList: bad item");

  expectInputErrorOr([&] {
    const double x = talon::parseReal(text, "--sigma");
    require(std::isfinite(x), "parseReal: non-finite number accepted");
  });
  expectInputErrorOr([&] {
    const std::int64_t i = talon::parseInteger(text, "--conditions", -1000, 1000);
    require(i >= -1000 && i <= 1000, "parseInteger: out of range accepted");
    require(std::to_string(i) == canonicalInteger(text), "parseInteger: digits do not read back");
  });
  expectInputErrorOr([&] {
    const std::int64_t i = talon::parseInteger(text, "--jobs");
    require(std::to_string(i) == canonicalInteger(text), "parseInteger: digits do not read back");
  });
  expectInputErrorOr([&] {
    const std::uint64_t u = talon::parseUnsigned(text, "--seed");
    const std::string t = trimmed(text);
    require(allDigits(t, t[0] == '+' ? 1 : 0), "parseUnsigned: accepted a non-digit text");
    require(std::to_string(u) == canonicalInteger(text), "parseUnsigned: digits do not read back");
  });
  return 0;
}
