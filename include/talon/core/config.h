/// @file
/// Helpers for Talon's config structs: YAML loading that names the file and the field in every
/// error, rejects unknown keys (a typo must not silently keep a default), and range checks for
/// `validate()`.
///
/// A config struct has in-class defaults, one doc line per field (unit, range), a
/// `validate(source)` that throws talon::ConfigError naming the offending field, and a loader
/// that reads a YAML mapping with a YamlReader. Absent keys keep their defaults.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "talon/core/enum_names.h"
#include "talon/core/error.h"
#include "talon/core/types.h"

namespace talon {

/// Reads the fields of one YAML mapping. Every error message has the form
/// "<file>: <dotted.key>: <what is wrong>".
class YamlReader {
 public:
  /// Parses @p path; throws ConfigError if it cannot be read or is not a YAML mapping.
  static YamlReader fromFile(const std::string& path);
  /// Parses YAML text (e.g. in tests); @p source names it in errors.
  static YamlReader fromString(const std::string& text, const std::string& source);

  /// Reads an optional scalar; the current value is kept when the key is absent.
  void read(const std::string& key, double& value);
  void read(const std::string& key, int& value);
  void read(const std::string& key, bool& value);
  void read(const std::string& key, std::string& value);
  /// Reads an optional non-negative integer (seeds).
  void read(const std::string& key, std::uint64_t& value);
  /// Reads an optional sequence of three numbers.
  void read(const std::string& key, Vec3& value);
  /// Reads an optional non-empty sequence of numbers / integers.
  void read(const std::string& key, std::vector<double>& value);
  void read(const std::string& key, std::vector<int>& value);
  /// The mappings of an optional list at @p key (empty when absent); marks the key as used.
  /// Each element's messages name "<key>[i].".
  std::vector<YamlReader> list(const std::string& key);
  /// Reads an optional angle given in degrees in the file into @p radians.
  void readDegrees(const std::string& key, double& radians);
  /// Reads an optional name of one of E's values (EnumNames) into @p value; ConfigError naming
  /// the choices for another name.
  template <class E>
  void readChoice(const std::string& key, E& value) {
    std::string name = enumName(value);
    read(key, name);
    const std::optional<E> v = findEnum<E>(name);
    if (!v) throw ConfigError(enumChoiceError<E>(where(key), name));
    value = *v;
  }

  /// True when the mapping has @p key.
  bool has(const std::string& key) const;
  /// The sub-mapping at @p key (an empty mapping when absent); marks the key as used.
  YamlReader child(const std::string& key);
  /// Marks @p key as handled elsewhere (e.g. a list parsed by the caller).
  void markUsed(const std::string& key) { used_.insert(key); }
  /// Throws ConfigError if the mapping has a key that was never read.
  void finish() const;

  /// The file (or source) name, for messages.
  const std::string& source() const { return *source_; }
  /// "<source>: <prefix.key>" for messages about @p key.
  std::string where(const std::string& key) const;

 private:
  YamlReader(YAML::Node node, std::shared_ptr<const std::string> source, std::string prefix);
  YAML::Node get(const std::string& key);
  double toNumber(const YAML::Node& node, const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> source_;
  std::string prefix_;
  std::set<std::string> used_;
};

/// Range checks for `validate()`. Each throws ConfigError "<source>: <field> must be ... (got x)".
class FieldCheck {
 public:
  /// @p source names the file (or "<defaults>") in messages; @p prefix is the dotted path.
  FieldCheck(std::string source, std::string prefix = "")
      : source_(std::move(source)), prefix_(std::move(prefix)) {}

  /// Finite and > 0.
  void positive(const std::string& field, double value) const;
  /// Finite and >= 0.
  void nonNegative(const std::string& field, double value) const;
  /// Finite and within [lo, hi].
  void inRange(const std::string& field, double value, double lo, double hi) const;
  /// Finite.
  void finite(const std::string& field, double value) const;
  /// All entries finite.
  void finite(const std::string& field, const Vec3& value) const;
  /// @p lo_value < @p hi_value (both named).
  void less(const std::string& lo_field, double lo_value, const std::string& hi_field,
            double hi_value) const;
  /// Throws with a free-form message about @p field when @p ok is false.
  void require(bool ok, const std::string& field, const std::string& message) const;
  /// A checker for a nested struct, with "<prefix>.<name>" as prefix.
  FieldCheck nested(const std::string& name) const;

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const;
  std::string source_;
  std::string prefix_;
};

}  // namespace talon
