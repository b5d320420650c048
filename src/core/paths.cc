#include "talon/core/paths.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace talon {

namespace {

namespace fs = std::filesystem;

bool holdsData(const fs::path& root) {
  std::error_code ec;
  return fs::is_regular_file(root / "config" / "robot.yaml", ec);
}

std::string findRoot() {
  if (const char* env = std::getenv("TALON_DATA_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "talon";
    if (holdsData(installed)) return installed.string();
  }
  if (holdsData(TALON_SOURCE_DIR)) return TALON_SOURCE_DIR;
#ifdef TALON_INSTALL_DATADIR
  return TALON_INSTALL_DATADIR;
#else
  return TALON_SOURCE_DIR;
#endif
}

}  // namespace

std::string dataRoot() {
  static const std::string root = findRoot();  // the environment and the tree do not move
  return root;
}

std::string dataPath(const std::string& relative) {
  return dataRoot() + "/" + relative;
}

}  // namespace talon
