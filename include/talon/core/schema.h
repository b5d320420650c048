/// @file
/// Settings declared once. A settings struct lists its fields in one X-macro (the pattern of
/// MuJoCo's mjxmacro.h):
///
///     #define TALON_HEURISTIC_FIELDS(X)
///       X(double, speed_m_s, 1.5, "m/s", Range::positive(), "cruise speed")
///       X(int, max_expansions, 200000, "", Range::atLeast(1), "A* expansion budget")
///
/// (each line but the last ending in a backslash).
///
/// `TALON_DECLARE_FIELDS(TALON_HEURISTIC_FIELDS)` inside the struct declares the members with
/// their defaults, and `Schema<S>` built from the same list drives YAML reading (unknown keys
/// refused), validation naming the offending field, `talon config show`, and the shipped-file
/// agreement test. A field of a struct type that has a schema is a nested mapping.
///
/// Angles: a field whose name ends in `_rad` and whose unit is "deg" is stored in radians and
/// written in files in degrees under the key ending in `_deg`.
#pragma once

#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "talon/core/config.h"
#include "talon/core/enum_names.h"
#include "talon/core/error.h"
#include "talon/core/types.h"

namespace talon {

/// Allowed values of a numeric field (each entry of a vector field); every bound also
/// requires the value to be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();  ///< lower bound
  double hi = std::numeric_limits<double>::infinity();   ///< upper bound
  bool lo_open = false;                                  ///< lo itself excluded
  bool none = false;                                     ///< no check (strings, nested)

  /// Any finite value.
  static Range finite() { return {}; }
  /// > 0.
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  /// >= 0.
  static Range nonNegative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  /// >= lo.
  static Range atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  /// [lo, hi].
  static Range closed(double lo, double hi) { return {lo, hi}; }
  /// (lo, hi].
  static Range leftOpen(double lo, double hi) { return {lo, hi, true}; }
  /// Not a number (strings, nested structs).
  static Range unchecked() {
    Range r;
    r.none = true;
    return r;
  }
  /// True when @p value is finite and inside.
  bool contains(double value) const;
  /// "> 0", ">= 1", "[2, 32]", "finite" or "" (unchecked).
  std::string text() const;
};

/// One row of `talon config show`.
struct FieldRow {
  std::string key;       ///< dotted key as in the file
  std::string value;     ///< current value
  std::string fallback;  ///< the struct default
  std::string unit;      ///< unit ("" for none)
  std::string range;     ///< allowed values
  std::string doc;       ///< one-line description
};

template <class S>
class Schema;

namespace detail {
template <class T, class = void>
struct HasSchema : std::false_type {};
template <class T>
struct HasSchema<T, std::void_t<decltype(T::schema())>> : std::true_type {};
template <class T, class = void>
struct HasEnumNames : std::false_type {};
template <class T>
struct HasEnumNames<T, std::void_t<decltype(EnumNames<T>::names)>> : std::true_type {};

// Per-type reading, checking and printing of one value.
void readValue(YamlReader& r, const std::string& key, double& v);
void readValue(YamlReader& r, const std::string& key, int& v);
void readValue(YamlReader& r, const std::string& key, bool& v);
void readValue(YamlReader& r, const std::string& key, std::string& v);
void readValue(YamlReader& r, const std::string& key, Vec3& v);
void readValue(YamlReader& r, const std::string& key, std::uint64_t& v);
void readValue(YamlReader& r, const std::string& key, std::vector<double>& v);
void readValue(YamlReader& r, const std::string& key, std::vector<int>& v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range, double v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range, int v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range, std::uint64_t v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range, const Vec3& v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range,
                const std::vector<double>& v);
void checkValue(const FieldCheck& c, const std::string& key, const Range& range,
                const std::vector<int>& v);
inline void checkValue(const FieldCheck&, const std::string&, const Range&, bool) {}
inline void checkValue(const FieldCheck&, const std::string&, const Range&, const std::string&) {}
std::string valueText(double v);
std::string valueText(int v);
std::string valueText(bool v);
std::string valueText(const std::string& v);
std::string valueText(const Vec3& v);
std::string valueText(std::uint64_t v);
std::string valueText(const std::vector<double>& v);
std::string valueText(const std::vector<int>& v);
// YAML emission of one value (vectors as flow sequences).
void emitValue(YAML::Emitter& e, double v);
void emitValue(YAML::Emitter& e, int v);
void emitValue(YAML::Emitter& e, bool v);
void emitValue(YAML::Emitter& e, const std::string& v);
void emitValue(YAML::Emitter& e, const Vec3& v);
void emitValue(YAML::Emitter& e, std::uint64_t v);
void emitValue(YAML::Emitter& e, const std::vector<double>& v);
void emitValue(YAML::Emitter& e, const std::vector<int>& v);
/// The comment written after a field: "[unit] doc; range".
std::string fieldComment(const char* unit, const char* doc, const Range& range);
/// The file key of a member: `x_rad` with unit "deg" is `x_deg`, anything else itself.
std::string fileKey(const char* name, const char* unit);
/// True for an angle stored in radians and written in degrees.
bool isDegrees(const char* name, const char* unit);
/// "# line\n" for each line of @p text.
std::string commentBlock(const std::string& text);
}  // namespace detail

/// The declared fields of settings struct @p S (see the file comment). Immutable once built.
template <class S>
class Schema {
 public:
  /// Cross-field rules (e.g. min < max) checked after the per-field ranges.
  using Relations = std::function<void(const FieldCheck&, const S&)>;

  /// Declares member @p member read from file key @p name (see the angle rule above).
  template <class T>
  Schema& field(const char* name, T S::*member, const T& default_value, const char* unit,
                const Range& range, const char* doc) {
    Entry e;
    e.key = detail::fileKey(name, unit);
    const std::string key = e.key;
    if constexpr (detail::HasSchema<T>::value) {
      const Schema<T>* sub = &T::schema();
      e.read = [key, member, sub](YamlReader& r, S& s) {
        YamlReader c = r.child(key);
        sub->read(c, s.*member);
      };
      e.check = [key, member, sub](const FieldCheck& c, const S& s) {
        sub->check(c.nested(key), s.*member);
      };
      e.rows = [key, member, sub](const S& s, const std::string& prefix,
                                  std::vector<FieldRow>* rows) {
        sub->rows(s.*member, prefix + key + ".", rows);
      };
      e.keys = [key, sub](const std::string& prefix, std::vector<std::string>* keys) {
        sub->keys(prefix + key + ".", keys);
      };
      e.emit = [key, member, sub, doc](YAML::Emitter& out, const S& s) {
        out << YAML::Key << key << YAML::Comment(doc) << YAML::Value;
        sub->emit(out, s.*member);
      };
    } else {
      const bool degrees = detail::isDegrees(name, unit);
      e.read = [key, member, degrees](YamlReader& r, S& s) {
        if constexpr (detail::HasEnumNames<T>::value) {
          r.readChoice(key, s.*member);
        } else if constexpr (std::is_enum_v<T>) {
          int v = static_cast<int>(s.*member);
          r.read(key, v);
          s.*member = static_cast<T>(v);
        } else if constexpr (std::is_same_v<T, double>) {
          if (degrees)
            r.readDegrees(key, s.*member);
          else
            r.read(key, s.*member);
        } else {
          detail::readValue(r, key, s.*member);
        }
      };
      e.check = [key, member, range, degrees](const FieldCheck& c, const S& s) {
        if constexpr (detail::HasEnumNames<T>::value) {
          c.require(std::string(enumName(s.*member)) != "?", key, "not one of the declared values");
        } else if constexpr (std::is_enum_v<T>) {
          detail::checkValue(c, key, range, static_cast<int>(s.*member));
        } else if constexpr (std::is_same_v<T, double>) {
          if (!range.none)
            detail::checkValue(c, key, range, degrees ? rad2deg(s.*member) : s.*member);
        } else if (!range.none) {
          detail::checkValue(c, key, range, s.*member);
        }
      };
      auto text = [degrees](const T& v) {
        if constexpr (detail::HasEnumNames<T>::value)
          return std::string(enumName(v));
        else if constexpr (std::is_enum_v<T>)
          return detail::valueText(static_cast<int>(v));
        else if constexpr (std::is_same_v<T, double>)
          return detail::valueText(degrees ? rad2deg(v) : v);
        else
          return detail::valueText(v);
      };
      const std::string default_text = text(default_value);
      e.rows = [key, member, unit, range, doc, text, default_text](
                   const S& s, const std::string& prefix, std::vector<FieldRow>* rows) {
        rows->push_back({prefix + key, text(s.*member), default_text, unit, range.text(), doc});
      };
      e.keys = [key](const std::string& prefix, std::vector<std::string>* keys) {
        keys->push_back(prefix + key);
      };
      e.emit = [key, member, unit, range, doc, degrees](YAML::Emitter& out, const S& s) {
        out << YAML::Key << key << YAML::Value;
        if constexpr (detail::HasEnumNames<T>::value)
          detail::emitValue(out, std::string(enumName(s.*member)));
        else if constexpr (std::is_enum_v<T>)
          detail::emitValue(out, static_cast<int>(s.*member));
        else if constexpr (std::is_same_v<T, double>)
          detail::emitValue(out, degrees ? rad2deg(s.*member) : s.*member);
        else
          detail::emitValue(out, s.*member);
        out << YAML::Comment(detail::fieldComment(unit, doc, range));
      };
    }
    entries_.push_back(std::move(e));
    return *this;
  }

  /// Adds the cross-field rules.
  Schema& relations(Relations rules) {
    relations_ = std::move(rules);
    return *this;
  }

  /// Reads the declared fields of the mapping @p r into @p s (absent keys keep their values)
  /// and refuses keys that are not declared.
  void read(YamlReader& r, S& s) const {
    for (const Entry& e : entries_)
      e.read(r, s);
    r.finish();
  }
  /// Checks every range and the relations; throws ConfigError naming the field.
  void check(const FieldCheck& c, const S& s) const {
    for (const Entry& e : entries_)
      e.check(c, s);
    if (relations_) relations_(c, s);
  }
  /// Validates @p s; @p source names the file (or "<defaults>") in messages.
  void validate(const S& s, const std::string& source) const { check(FieldCheck(source), s); }
  /// Loads and validates a settings file (absent fields keep the struct defaults).
  S load(const std::string& path) const {
    YamlReader r = YamlReader::fromFile(path);
    S s;
    read(r, s);
    validate(s, path);
    return s;
  }
  /// Every field with its current value, unit, range and doc (nested fields dotted).
  void rows(const S& s, const std::string& prefix, std::vector<FieldRow>* out) const {
    for (const Entry& e : entries_)
      e.rows(s, prefix, out);
  }
  std::vector<FieldRow> rows(const S& s) const {
    std::vector<FieldRow> out;
    rows(s, "", &out);
    return out;
  }
  /// Writes @p s as a YAML mapping, each field with its documentation as a comment.
  void emit(YAML::Emitter& out, const S& s) const {
    out << YAML::BeginMap;
    for (const Entry& e : entries_)
      e.emit(out, s);
    out << YAML::EndMap;
  }
  /// The YAML text of @p s with a leading comment @p header (one "# " line per line).
  std::string yaml(const S& s, const std::string& header) const {
    YAML::Emitter out;
    emit(out, s);
    return detail::commentBlock(header) + out.c_str() + "\n";
  }
  /// The dotted keys of every leaf field.
  void keys(const std::string& prefix, std::vector<std::string>* out) const {
    for (const Entry& e : entries_)
      e.keys(prefix, out);
  }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    keys("", &out);
    return out;
  }

 private:
  struct Entry {
    std::string key;
    std::function<void(YamlReader&, S&)> read;
    std::function<void(const FieldCheck&, const S&)> check;
    std::function<void(const S&, const std::string&, std::vector<FieldRow>*)> rows;
    std::function<void(const std::string&, std::vector<std::string>*)> keys;
    std::function<void(YAML::Emitter&, const S&)> emit;
  };
  std::vector<Entry> entries_;
  Relations relations_;
};

/// A plain-text table of @p rows: field, value, unit, range, meaning (and the default where
/// the value differs from it).
std::string fieldTable(const std::vector<FieldRow>& rows);

/// The dotted keys of every leaf of a YAML file (lists of scalars are leaves); for the test
/// that shipped files name exactly the declared fields.
std::vector<std::string> yamlLeafKeys(const std::string& path);

}  // namespace talon

/// Declares the members of an X-macro field list with their defaults.
#define TALON_DECLARE_FIELD(type, name, default_value, unit, range, doc) type name = default_value;
#define TALON_DECLARE_FIELDS(LIST) LIST(TALON_DECLARE_FIELD)

/// Adds each field of an X-macro list to the schema object `schema` of struct type `S`.
#define TALON_SCHEMA_FIELD(type, name, default_value, unit, range, doc) \
  schema.field<type>(#name, &S::name, default_value, unit, range, doc);
#define TALON_SCHEMA_FIELDS(LIST) LIST(TALON_SCHEMA_FIELD)

/// Defines `const Schema<STRUCT>& STRUCT::schema()` from the X-macro field list LIST.
#define TALON_DEFINE_SCHEMA(STRUCT, LIST) TALON_DEFINE_SCHEMA_WITH_RELATIONS(STRUCT, LIST, nullptr)
/// The same with cross-field rules: RELATIONS is a function (const FieldCheck&, const STRUCT&).
#define TALON_DEFINE_SCHEMA_WITH_RELATIONS(STRUCT, LIST, RELATIONS) \
  const ::talon::Schema<STRUCT>& STRUCT::schema() {                 \
    static const ::talon::Schema<STRUCT> instance = [] {            \
      using S = STRUCT;                                             \
      ::talon::Schema<S> schema;                                    \
      TALON_SCHEMA_FIELDS(LIST)                                     \
      schema.relations(RELATIONS);                                  \
      return schema;                                                \
    }();                                                            \
    return instance;                                                \
  }
