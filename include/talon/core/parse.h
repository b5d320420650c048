/// @file
/// Parsing of numbers given on a command line or in a list file: every entry must be a whole,
/// finite decimal number; the message names what was being read.
#pragma once

#include <string>
#include <vector>

#include "talon/core/types.h"

namespace talon {

/// Parses "a,b,c" into exactly @p count finite numbers; throws InputError naming @p what.
std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what);

/// Parses "x,y,z" into a Vec3; throws InputError naming @p what.
Vec3 parseVec3(const std::string& text, const std::string& what);

}  // namespace talon
