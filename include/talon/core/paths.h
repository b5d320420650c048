/// @file
/// Where Talon's shipped data lives: config/, models/, tools/ and web/. One function decides it
/// for every default path, so a build tree, an installed tree and a relocated copy all work.
#pragma once

#include <string>

namespace talon {

/// The data root, decided at its first use: the first of
///  1. the environment variable TALON_DATA_DIR, when set and not empty (the Python module sets
///     it to its own tree's data);
///  2. the root registered by registerInstalledDataRoot (a program built against an installed
///     Talon: talonConfig.cmake adds a source file that registers PREFIX/share/talon);
///  3. `<directory of the running program>/../share/talon`, when it holds config/robot.yaml
///     (the talon program of an installed tree);
///  4. the source tree the library was built from (TALON_SOURCE_DIR), when it holds
///     config/robot.yaml (programs of the build tree);
///  5. the install prefix's share/talon the library was configured with (TALON_INSTALL_DATADIR).
std::string dataRoot();

/// Registers the data root of an installed tree (step 2 above); called during static
/// initialization by the file talonConfig.cmake adds to its users' programs. Returns true.
bool registerInstalledDataRoot(const std::string& root);

/// `dataRoot()/relative`, e.g. dataPath("config/robot.yaml").
std::string dataPath(const std::string& relative);

}  // namespace talon
