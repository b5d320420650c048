#include "talon/core/schema.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "talon/core/error.h"

namespace talon {

bool Range::contains(double value) const {
  if (none) return true;
  if (!std::isfinite(value)) return false;
  return (lo_open ? value > lo : value >= lo) && value <= hi;
}

std::string Range::text() const {
  if (none) return "";
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) return fmt::format("{}{}, {}]", lo_open ? "(" : "[", lo, hi);
  if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
  if (has_hi) return fmt::format("<= {}", hi);
  return "finite";
}

namespace detail {

void readValue(YamlReader& r, const std::string& key, double& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, int& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, bool& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, std::string& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, Vec3& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, std::uint64_t& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, std::vector<double>& v) {
  r.read(key, v);
}
void readValue(YamlReader& r, const std::string& key, std::vector<int>& v) {
  r.read(key, v);
}

namespace {
// No setting of a robot, a scene or a solver is meaningfully beyond 1e9 in its SI unit; larger
// values (1e308 masses) only turn the arithmetic into inf/NaN, so every number is capped.
constexpr double kMagnitudeCap = 1e9;

void checkNumber(const FieldCheck& c, const std::string& key, const Range& range, double v) {
  c.finite(key, v);
  c.require(std::abs(v) <= kMagnitudeCap || range.none, key,
            fmt::format("is implausibly large (|{}| > {})", v, kMagnitudeCap));
  c.require(range.contains(v), key, fmt::format("must be {} (got {})", range.text(), v));
}
}  // namespace

void checkValue(const FieldCheck& c, const std::string& key, const Range& range, double v) {
  checkNumber(c, key, range, v);
}

void checkValue(const FieldCheck& c, const std::string& key, const Range& range, int v) {
  checkNumber(c, key, range, static_cast<double>(v));
}

void checkValue(const FieldCheck& c, const std::string& key, const Range& range, std::uint64_t v) {
  c.require(range.contains(static_cast<double>(v)), key,
            fmt::format("must be {} (got {})", range.text(), v));
}

void checkValue(const FieldCheck& c, const std::string& key, const Range& range, const Vec3& v) {
  for (int i = 0; i < 3; ++i)
    checkNumber(c, key, range, v[i]);
}

void checkValue(const FieldCheck& c, const std::string& key, const Range& range,
                const std::vector<double>& v) {
  c.require(!v.empty(), key, "needs at least one value");
  for (double x : v)
    checkNumber(c, key, range, x);
}

void checkValue(const FieldCheck& c, const std::string& key, const Range& range,
                const std::vector<int>& v) {
  c.require(!v.empty(), key, "needs at least one value");
  for (int x : v)
    c.require(range.contains(x), key, fmt::format("must be {} (got {})", range.text(), x));
}

std::string valueText(double v) {
  return fmt::format("{}", v);
}
std::string valueText(int v) {
  return fmt::format("{}", v);
}
std::string valueText(bool v) {
  return v ? "true" : "false";
}
std::string choiceList(const char* const* names, std::size_t count) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i)
    out += (i == 0 ? "" : i + 1 == count ? " or " : ", ") + std::string(names[i]);
  return out;
}

std::string valueText(const std::string& v) {
  return v;
}
std::string valueText(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
}
std::string valueText(std::uint64_t v) {
  return fmt::format("{}", v);
}
std::string valueText(const std::vector<double>& v) {
  return fmt::format("[{}]", fmt::join(v, ", "));
}
std::string valueText(const std::vector<int>& v) {
  return fmt::format("[{}]", fmt::join(v, ", "));
}

void emitValue(YAML::Emitter& e, double v) {
  e << fmt::format("{}", v);
}
void emitValue(YAML::Emitter& e, int v) {
  e << v;
}
void emitValue(YAML::Emitter& e, bool v) {
  e << v;
}
void emitValue(YAML::Emitter& e, const std::string& v) {
  e << YAML::DoubleQuoted << v;
}
void emitValue(YAML::Emitter& e, const Vec3& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i)
    emitValue(e, v[i]);
  e << YAML::EndSeq;
}
void emitValue(YAML::Emitter& e, std::uint64_t v) {
  e << v;
}
void emitValue(YAML::Emitter& e, const std::vector<double>& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (double x : v)
    emitValue(e, x);
  e << YAML::EndSeq;
}
void emitValue(YAML::Emitter& e, const std::vector<int>& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int x : v)
    e << x;
  e << YAML::EndSeq;
}

std::string fieldComment(const char* unit, const char* doc, const Range& range) {
  std::string c;
  if (unit[0] != '\0') c += fmt::format("[{}] ", unit);
  c += doc;
  const std::string r = range.text();
  if (!r.empty() && r != "finite") c += "; " + r;
  return c;
}

std::string commentBlock(const std::string& text) {
  std::string out;
  std::size_t a = 0;
  while (a < text.size()) {
    const std::size_t b = std::min(text.find('\n', a), text.size());
    out += "# " + text.substr(a, b - a) + "\n";
    a = b + 1;
  }
  return out;
}

bool isDegrees(const char* name, const char* unit) {
  const std::string n(name);
  return std::string(unit) == "deg" && n.size() > 4 && n.compare(n.size() - 4, 4, "_rad") == 0;
}

std::string fileKey(const char* name, const char* unit) {
  const std::string n(name);
  return isDegrees(name, unit) ? n.substr(0, n.size() - 4) + "_deg" : n;
}

}  // namespace detail

namespace {
void collectLeaves(const YAML::Node& node, const std::string& prefix,
                   std::vector<std::string>* out) {
  for (const auto& entry : node) {
    const std::string key = prefix + entry.first.as<std::string>();
    if (entry.second.IsMap())
      collectLeaves(entry.second, key + ".", out);
    else
      out->push_back(key);
  }
}
}  // namespace

std::string fieldTable(const std::vector<FieldRow>& rows) {
  std::string out = fmt::format("{:<40} {:>24} {:>12} {:>14}  {}\n", "field", "value", "unit",
                                "range", "meaning");
  for (const FieldRow& row : rows)
    out += fmt::format(
        "{:<40} {:>24} {:>12} {:>14}  {}{}\n", row.key,
        row.value.size() > 24 ? row.value.substr(0, 21) + "..." : row.value, row.unit, row.range,
        row.doc,
        row.value == row.fallback
            ? ""
            : " (default " + (row.fallback.empty() ? std::string("none") : row.fallback) + ")");
  return out;
}

std::vector<std::string> yamlLeafKeys(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: malformed YAML: {}", path, e.what()));
  }
  std::vector<std::string> out;
  if (root.IsMap()) collectLeaves(root, "", &out);
  return out;
}

}  // namespace talon
