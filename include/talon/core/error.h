/// @file
/// Talon's three error levels (after Drake):
///  - TALON_ASSERT: internal invariant, checked in debug builds only;
///  - TALON_DEMAND: always-on check of an internal precondition, throws talon::InternalError;
///  - talon::InputError / talon::ConfigError: thrown for bad user input (files, configs,
///    arguments), with a message that names what is wrong.
/// Expected outcomes (no convergence, simulation diverged, grasp failed) are status values,
/// never exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace talon {

/// Bad user input: a malformed argument, a missing file, a value out of range.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration file or struct that fails to load or validate; the message names the file
/// and the field.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

/// A violated internal precondition (a bug in Talon, not in the input).
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void throwInternal(const char* condition, const char* file, int line,
                                const std::string& message);
}  // namespace detail

}  // namespace talon

/// Always-on precondition check; throws talon::InternalError with the condition and location.
#define TALON_DEMAND(condition, message)                                                         \
  do {                                                                                           \
    if (!(condition)) ::talon::detail::throwInternal(#condition, __FILE__, __LINE__, (message)); \
  } while (0)

#ifdef NDEBUG
#define TALON_ASSERT(condition) ((void)0)
#else
/// Debug-only internal invariant.
#define TALON_ASSERT(condition) TALON_DEMAND(condition, "assertion failed")
#endif
