/// @file
/// Names for the values of an enum: choices that files, the command line and Python spell as
/// words (a settings field of such a type is read, checked and written by name, see schema.h).
#pragma once

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>

#include "talon/core/error.h"

namespace talon {

/// The names of an enum's values. Specialize it next to the enum, one name per value in declaration
/// order (values 0 .. N - 1):
///
///     template <>
///     struct EnumNames<opt::PassTest> {
///       static constexpr const char* names[] = {"objective", "penalties"};
///     };
///
/// A schema field of such a type is read, checked and written by name; an enum without names
/// is an integer in files.
template <class E>
struct EnumNames;

namespace detail {
template <class T>
struct EnumOf {
  using type = T;
};
template <class E>
struct EnumOf<std::optional<E>> {
  using type = E;
};
/// "a, b or c".
std::string choiceList(const char* const* names, std::size_t count);
}  // namespace detail

/// E for E and for std::optional<E> (an optional choice: absent is unset).
template <class T>
using EnumOf = typename detail::EnumOf<T>::type;

/// The name of @p value ("?" outside the declared values).
template <class E>
const char* enumName(E value) {
  const auto& names = EnumNames<E>::names;
  const auto i = static_cast<std::size_t>(value);
  return i < std::size(names) ? names[i] : "?";
}

/// The value named @p name, if one is.
template <class E>
std::optional<E> findEnum(const std::string& name) {
  const auto& names = EnumNames<E>::names;
  for (std::size_t i = 0; i < std::size(names); ++i)
    if (name == names[i]) return static_cast<E>(i);
  return std::nullopt;
}

/// "<what> must be a, b or c (got '<name>')".
template <class E>
std::string enumChoiceError(const std::string& what, const std::string& name) {
  const auto& names = EnumNames<E>::names;
  return what + " must be " + detail::choiceList(names, std::size(names)) + " (got '" + name + "')";
}

/// The value named @p name; InputError (enumChoiceError) otherwise.
template <class E>
E parseEnum(const std::string& name, const std::string& what) {
  const std::optional<E> value = findEnum<E>(name);
  if (!value) throw InputError(enumChoiceError<E>(what, name));
  return *value;
}

}  // namespace talon
