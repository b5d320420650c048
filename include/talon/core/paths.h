/// @file
/// Where Talon's shipped data lives: config/, models/, tools/ and web/. One function decides it
/// for every default path, so a build tree, an installed tree and a relocated copy all work.
#pragma once

#include <string>

namespace talon {

/// The data root, the first of:
///  1. the environment variable TALON_DATA_DIR, when set and not empty;
///  2. `<directory of the running program>/../share/talon`, when it holds config/robot.yaml
///     (the program of an installed tree, `cmake --install`);
///  3. the source tree the library was built from (TALON_SOURCE_DIR), when it holds
///     config/robot.yaml;
///  4. the install prefix's share/talon the library was configured with (TALON_INSTALL_DATADIR).
std::string dataRoot();

/// `dataRoot()/relative`, e.g. dataPath("config/robot.yaml").
std::string dataPath(const std::string& relative);

}  // namespace talon
