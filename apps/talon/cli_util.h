/// @file
/// Small helpers shared by the `talon` subcommands: argument parsing and JSON output.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "talon/core/types.h"

namespace talon::cli {

/// Parses "a,b,c" into exactly @p count finite numbers; throws InputError naming @p what.
std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what);

/// Parses "x,y,z" into a Vec3; throws InputError naming @p what.
Vec3 parseVec3(const std::string& text, const std::string& what);

/// A JSON array from an Eigen vector.
nlohmann::ordered_json toJson(const VecX& v);

/// The @p q quantile (0..1) of @p values, linearly interpolated between order statistics; NaN
/// for no values.
double percentile(std::vector<double> values, double q);

/// Prints @p value as one line of JSON on stdout.
void printJson(const nlohmann::ordered_json& value);

}  // namespace talon::cli
