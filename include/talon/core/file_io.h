/// @file
/// File helpers: atomic writes (a crash or a kill never leaves a half-written result).
#pragma once

#include <string>

namespace talon {

/// Writes @p content to @p path atomically: to "<path>.tmp.<pid>" first, then renamed over
/// @p path. Throws InputError naming the path if it cannot be written.
void writeFileAtomic(const std::string& path, const std::string& content);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string readFile(const std::string& path);

}  // namespace talon
