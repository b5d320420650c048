/// @file
/// Reading a user's JSON file: parseJson refuses an object with the same key twice (nlohmann
/// keeps the last one silently, so an edited file could hold two values of which a reader sees
/// one), and jsonError reports without quoting the file: nlohmann's parse-error message ends
/// with the token it last read ("...; last read: '\"hunter2'"), which may be a secret of a file
/// given by mistake. Every reader of a user's JSON file (trajectory, initialization, outcome,
/// safetensors header) parses and reports through these.
#pragma once

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace talon {

/// The error parseJson throws for a repeated key (a nlohmann::json::exception, so that every
/// reader's catch of a syntax error reports it too).
class JsonDuplicateKey : public nlohmann::json::exception {
 public:
  JsonDuplicateKey() : exception(599, "an object has the same key twice") {}
};

/// @p text parsed as JSON; throws nlohmann::json::exception for a syntax error and
/// JsonDuplicateKey when an object has a key twice.
inline nlohmann::json parseJson(std::string_view text) {
  std::vector<std::set<std::string>> keys;  // of each object being read, innermost last
  const nlohmann::json::parser_callback_t check = [&keys](int, nlohmann::json::parse_event_t event,
                                                          nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end && !keys.empty()) keys.pop_back();
    if (event == Event::key && !keys.empty() &&
        !keys.back().insert(parsed.get<std::string>()).second)
      throw JsonDuplicateKey();
    return true;
  };
  return nlohmann::json::parse(text, check);
}

/// What went wrong in @p e, naming a syntax error by its byte offset only.
inline std::string jsonError(const nlohmann::json::exception& e) {
  if (dynamic_cast<const JsonDuplicateKey*>(&e) != nullptr)
    return "an object has the same key twice";
  if (const auto* p = dynamic_cast<const nlohmann::json::parse_error*>(&e))
    return fmt::format("syntax error at byte {}", p->byte);
  return e.what();
}

}  // namespace talon
