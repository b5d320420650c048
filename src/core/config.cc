#include "talon/core/config.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parse.h"

namespace talon {

YamlReader::YamlReader(YAML::Node node, std::shared_ptr<const std::string> source,
                       std::string prefix)
    : node_(std::move(node)), source_(std::move(source)), prefix_(std::move(prefix)) {}

namespace {
constexpr std::size_t kMaxSettingsNameLength = 64;

/// A settings name: a letter or '_', then letters, digits and '_' (every key of config/).
bool isSettingsName(const std::string& key) {
  if (key.empty() || key.size() > kMaxSettingsNameLength) return false;
  auto letter = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_';
  };
  if (!letter(key[0])) return false;
  for (const char ch : key)
    if (!letter(ch) && !(ch >= '0' && ch <= '9')) return false;
  return true;
}

// The line (1-based) where a second YAML document starts, or 0: yaml-cpp's Load reads the first
// document and ignores the rest, and its LoadAll can loop without end on malformed input (",\n["
// ran for minutes, found by fuzzing), so the document markers are found here. A "---" or "..."
// line ends what came before; content after one that followed content is a second document.
int secondDocumentLine(const std::string& text) {
  bool content = false, ended = false;
  int number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t stop = std::min(text.find('\n', start), text.size());
    std::string line = text.substr(start, stop - start);
    start = stop + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const bool marker = (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0) &&
                        (line.size() == 3 || line[3] == ' ' || line[3] == '\t');
    if (marker) {
      ended = ended || content;
      continue;
    }
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (ended) return number;
    content = true;
  }
  return 0;
}

// yaml-cpp keeps the first of two equal keys; a second one is almost always an edit that the
// user expects to win, so it is refused (at any depth), with its line.
void refuseDuplicateKeys(const YAML::Node& node, const std::string& source, int depth = 0) {
  if (depth > 64) throw ConfigError(source + ": YAML nested deeper than 64 levels");
  if (node.IsMap()) {
    std::set<std::string> keys;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar())
        throw ConfigError(fmt::format("{}: line {}: a mapping key must be a plain name", source,
                                      entry.first.Mark().line + 1));
      // A key that is no settings name is not quoted: the file may be anything (a user's
      // secrets given by mistake), and its line says where to look.
      if (!isSettingsName(entry.first.Scalar()))
        throw ConfigError(fmt::format(
            "{}: line {}: a key that is not a settings name (letters, digits and '_', at most "
            "{} characters): is this a Talon settings file?",
            source, entry.first.Mark().line + 1, kMaxSettingsNameLength));
      if (!keys.insert(entry.first.Scalar()).second)
        throw ConfigError(fmt::format("{}: line {}: duplicate key '{}'", source,
                                      entry.first.Mark().line + 1, entry.first.Scalar()));
      refuseDuplicateKeys(entry.second, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node)
      refuseDuplicateKeys(item, source, depth + 1);
  }
}

YAML::Node parseMapping(const std::string& text, const std::string& source,
                        bool allow_empty = true) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: malformed YAML: {}", source, e.what()));
  }
  // A file of only comments, "~" or "---" holds no settings: a truncated or wrong file, not a
  // request for the defaults (an explicit "{}" is one).
  if (node.IsNull() && !allow_empty)
    throw ConfigError(source + ": holds no settings (expected a YAML mapping of settings)");
  if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (const int line = secondDocumentLine(text); line > 0)
    throw ConfigError(fmt::format(
        "{}: line {}: a second YAML document (after '---' or '...'); a settings file is one",
        source, line));
  if (!node.IsMap())
    throw ConfigError(fmt::format("{}: expected a YAML mapping at top level", source));
  refuseDuplicateKeys(node, source);
  return node;
}
}  // namespace

YamlReader YamlReader::fromFile(const std::string& path) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const InputError& e) {
    throw ConfigError(e.what());
  }
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ConfigError(path + ": file is empty (expected a YAML mapping of settings)");
  return YamlReader(parseMapping(text, path, false), std::make_shared<const std::string>(path), "");
}

YamlReader YamlReader::fromString(const std::string& text, const std::string& source) {
  return YamlReader(parseMapping(text, source), std::make_shared<const std::string>(source), "");
}

std::string YamlReader::where(const std::string& key) const {
  return fmt::format("{}: {}{}", *source_, prefix_, key);
}

bool YamlReader::has(const std::string& key) const {
  return node_[key].IsDefined();
}

YAML::Node YamlReader::get(const std::string& key) {
  used_.insert(key);
  return node_[key];
}

double YamlReader::toNumber(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) throw ConfigError(where(key) + ": expected a number");
  // Plain decimal only: yaml-cpp would also read 0x10, .inf and .nan.
  if (!isDecimalNumber(node.Scalar()))
    throw ConfigError(
        fmt::format("{}: expected a finite decimal number, got '{}'", where(key), node.Scalar()));
  try {
    return parseReal(node.Scalar(), where(key));
  } catch (const InputError& e) {
    throw ConfigError(e.what());
  }
}

void YamlReader::read(const std::string& key, double& value) {
  const YAML::Node node = get(key);
  if (node.IsDefined()) value = toNumber(node, key);
}

void YamlReader::read(const std::string& key, int& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  const double number = toNumber(node, key);
  if (number != std::floor(number) || std::abs(number) > 2e9)
    throw ConfigError(fmt::format("{}: expected an integer, got {}", where(key), number));
  value = static_cast<int>(number);
}

void YamlReader::read(const std::string& key, bool& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  try {
    value = node.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(key) + ": expected true or false");
  }
}

void YamlReader::read(const std::string& key, std::string& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  if (!node.IsScalar()) throw ConfigError(where(key) + ": expected a string");
  value = node.Scalar();
}

void YamlReader::read(const std::string& key, Vec3& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  if (!node.IsSequence() || node.size() != 3)
    throw ConfigError(where(key) + ": expected a sequence of three numbers [x, y, z]");
  for (std::size_t i = 0; i < 3; ++i)
    value[static_cast<int>(i)] = toNumber(node[i], key);
}

void YamlReader::read(const std::string& key, std::uint64_t& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  const double number = toNumber(node, key);
  if (number != std::floor(number) || number < 0.0 || number > 9.007199254740992e15)
    throw ConfigError(
        fmt::format("{}: expected a non-negative integer, got {}", where(key), node.Scalar()));
  value = static_cast<std::uint64_t>(number);
}

void YamlReader::read(const std::string& key, std::vector<double>& value) {
  const YAML::Node node = get(key);
  if (!node.IsDefined()) return;
  if (!node.IsSequence() || node.size() == 0)
    throw ConfigError(where(key) + ": expected a non-empty sequence of numbers");
  value.clear();
  for (std::size_t i = 0; i < node.size(); ++i)
    value.push_back(toNumber(node[i], key));
}

void YamlReader::read(const std::string& key, std::vector<int>& value) {
  std::vector<double> numbers;
  read(key, numbers);
  if (numbers.empty()) return;
  value.clear();
  for (double number : numbers) {
    if (number != std::floor(number) || std::abs(number) > 2e9)
      throw ConfigError(fmt::format("{}: expected integers, got {}", where(key), number));
    value.push_back(static_cast<int>(number));
  }
}

std::vector<YamlReader> YamlReader::list(const std::string& key) {
  const YAML::Node node = get(key);
  std::vector<YamlReader> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) throw ConfigError(where(key) + ": expected a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsMap())
      throw ConfigError(fmt::format("{}[{}]: expected a mapping", where(key), i));
    out.push_back(YamlReader(node[i], source_, fmt::format("{}{}[{}].", prefix_, key, i)));
  }
  return out;
}

void YamlReader::readDegrees(const std::string& key, double& radians) {
  double degrees = rad2deg(radians);
  read(key, degrees);
  radians = deg2rad(degrees);
}

YamlReader YamlReader::child(const std::string& key) {
  YAML::Node node = get(key);
  if (!node.IsDefined() || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) throw ConfigError(where(key) + ": expected a mapping");
  return YamlReader(node, source_, prefix_ + key + ".");
}

void YamlReader::finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (!used_.count(key)) throw ConfigError(where(key) + ": unknown field");
  }
}

void FieldCheck::fail(const std::string& field, const std::string& message) const {
  throw ConfigError(fmt::format("{}: {}{}: {}", source_, prefix_, field, message));
}

void FieldCheck::finite(const std::string& field, double value) const {
  if (!std::isfinite(value)) fail(field, "must be finite");
}

void FieldCheck::finite(const std::string& field, const Vec3& value) const {
  if (!value.allFinite()) fail(field, "must be finite");
}

void FieldCheck::positive(const std::string& field, double value) const {
  finite(field, value);
  if (!(value > 0.0)) fail(field, fmt::format("must be > 0 (got {})", value));
}

void FieldCheck::nonNegative(const std::string& field, double value) const {
  finite(field, value);
  if (!(value >= 0.0)) fail(field, fmt::format("must be >= 0 (got {})", value));
}

void FieldCheck::inRange(const std::string& field, double value, double lo, double hi) const {
  finite(field, value);
  if (!(value >= lo && value <= hi))
    fail(field, fmt::format("must be in [{}, {}] (got {})", lo, hi, value));
}

void FieldCheck::less(const std::string& lo_field, double lo_value, const std::string& hi_field,
                      double hi_value) const {
  finite(lo_field, lo_value);
  finite(hi_field, hi_value);
  if (!(lo_value < hi_value))
    fail(lo_field,
         fmt::format("must be < {}{} (got {} >= {})", prefix_, hi_field, lo_value, hi_value));
}

void FieldCheck::require(bool ok, const std::string& field, const std::string& message) const {
  if (!ok) fail(field, message);
}

FieldCheck FieldCheck::nested(const std::string& name) const {
  return FieldCheck(source_, prefix_ + name + ".");
}

}  // namespace talon
