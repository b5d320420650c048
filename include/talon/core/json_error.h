/// @file
/// Errors of reading a JSON file without quoting it: nlohmann's parse-error message ends with
/// the token it last read ("...; last read: '\"hunter2'"), which may be a secret of a file given
/// by mistake. Every reader of a user's JSON file (trajectory, initialization, outcome,
/// safetensors header) reports through this.
#pragma once

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <string>

namespace talon {

/// What went wrong in @p e, naming a syntax error by its byte offset only.
inline std::string jsonError(const nlohmann::json::exception& e) {
  if (const auto* p = dynamic_cast<const nlohmann::json::parse_error*>(&e))
    return fmt::format("syntax error at byte {}", p->byte);
  return e.what();
}

}  // namespace talon
