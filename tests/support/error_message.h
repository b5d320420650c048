/// @file
/// The message of the ConfigError a call throws ("" when it throws none), for tests that
/// check what an error names.
#pragma once

#include <functional>
#include <string>

#include "talon/core/error.h"

namespace talon::test {

inline std::string configErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace talon::test
