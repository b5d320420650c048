/// @file
/// The figures: drawn by the Python plotters in tools/ (Debian's matplotlib) from the JSON the
/// library writes; nothing here links a plotting library.
#pragma once

#include <string>
#include <vector>

namespace talon::view {

/// Runs /usr/bin/python3 tools/@p script with @p args as its argv (no shell: any file name is
/// passed as it is); throws InputError if it cannot start or fails.
void plot(const std::string& script, const std::vector<std::string>& args);

}  // namespace talon::view
