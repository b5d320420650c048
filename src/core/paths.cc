#include "talon/core/paths.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

namespace talon {

namespace {

namespace fs = std::filesystem;

bool holdsData(const fs::path& root) {
  std::error_code ec;
  return fs::is_regular_file(root / "config" / "robot.yaml", ec);
}

std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}
std::string& registered() {
  static std::string root;
  return root;
}

std::string findRoot() {
  if (const char* env = std::getenv("TALON_DATA_DIR"); env != nullptr && *env != '\0') return env;
  {
    std::lock_guard<std::mutex> lock(registryMutex());
    if (!registered().empty()) return registered();
  }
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

bool registerInstalledDataRoot(const std::string& root) {
  std::lock_guard<std::mutex> lock(registryMutex());
  registered() = root;
  return true;
}

std::string dataRoot() {
  static const std::string root = findRoot();  // the environment and the tree do not move
  return root;
}

std::string dataPath(const std::string& relative) {
  return dataRoot() + "/" + relative;
}

}  // namespace talon
