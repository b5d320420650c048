#include "talon/core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "talon/core/error.h"

namespace talon {

namespace {
std::string why() {
  return std::strerror(errno);
}

// Refuses an existing target that is not a regular file (lstat: a symlink is not followed).
void checkTarget(const std::string& path) {
  if (path.empty()) throw InputError("empty output path");
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;  // absent: fine
  const char* kind = S_ISLNK(st.st_mode)                          ? "a symbolic link"
                     : S_ISDIR(st.st_mode)                        ? "a directory"
                     : S_ISFIFO(st.st_mode)                       ? "a FIFO"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                     : S_ISSOCK(st.st_mode)                       ? "a socket"
                                                                  : nullptr;
  if (kind != nullptr)
    throw InputError(path + ": is " + kind + ", not a regular file; refusing to replace it");
}

mode_t processUmask() {
  static const mode_t mask = [] {
    const mode_t m = ::umask(0);  // read it once, before any thread starts writing
    ::umask(m);
    return m;
  }();
  return mask;
}

std::string directoryOf(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return dir.empty() ? "." : dir;
}
}  // namespace

void atomicWriteFaultPoint() {
  static std::atomic<long> writes{0};
  static const long kill_at = [] {
    const char* v = std::getenv("TALON_KILL_AT_WRITE");
    return v == nullptr ? 0L : std::strtol(v, nullptr, 10);
  }();
  if (kill_at > 0 && ++writes == kill_at) ::raise(SIGKILL);
}

std::string temporaryFileFor(const std::string& path, bool keep_extension) {
  checkTarget(path);
  // keep_extension: "out.png" -> "out.tmp.XXXXXX.png" (writers that pick the format by it).
  const std::string ext =
      keep_extension ? std::filesystem::path(path).extension().string() : std::string();
  const std::string stem = path.substr(0, path.size() - ext.size());
  std::vector<char> name(stem.begin(), stem.end());
  for (char c : ".tmp.XXXXXX" + ext)
    name.push_back(c);
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), static_cast<int>(ext.size()));
  if (fd < 0) throw InputError(path + ": cannot write (" + why() + ")");
  // mkstemp makes 0600; the result gets the mode a plain create would (0666 minus the umask),
  // or the mode of the file it replaces.
  struct stat old {};
  ::fchmod(fd, ::stat(path.c_str(), &old) == 0 ? (old.st_mode & 07777) : (0666 & ~processUmask()));
  ::close(fd);
  return std::string(name.data());
}

void commitTemporaryFile(const std::string& temporary, const std::string& path) {
  atomicWriteFaultPoint();
  try {
    checkTarget(path);  // it may have appeared since
  } catch (...) {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = why();
    std::remove(temporary.c_str());
    throw InputError(path + ": cannot write (" + reason + ")");
  }
}

namespace {
// Writes @p content over the file @p path; false when a write fails (a full disk).
bool writeContent(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out << content;
  if (out) out.flush();
  return static_cast<bool>(out);
}
}  // namespace

StagedOutputs::~StagedOutputs() {
  for (const auto& [temporary, path] : staged_)
    std::remove(temporary.c_str());
}

std::string StagedOutputs::write(const std::string& path, const std::string& content) {
  const std::string tmp = temporary(path);
  if (!writeContent(tmp, content))
    throw InputError(path + ": write failed (disk full or not writable)");
  return tmp;
}

std::string StagedOutputs::temporary(const std::string& path) {
  staged_.emplace_back(temporaryFileFor(path, true), path);
  return staged_.back().first;
}

void StagedOutputs::commit() {
  for (const auto& [temporary, path] : staged_) {
    std::error_code ec;
    if (std::filesystem::file_size(temporary, ec) == 0 && !ec)
      throw InputError(path + ": its writer left it empty; nothing written");
  }
  // Last staged, first renamed: the first output (the command's result, e.g. simulate's outcome)
  // appears last, so a process killed between two renames never leaves it without the others.
  while (!staged_.empty()) {
    commitTemporaryFile(staged_.back().first, staged_.back().second);
    staged_.pop_back();
  }
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = temporaryFileFor(path);
  if (!writeContent(tmp, content)) {
    std::remove(tmp.c_str());
    throw InputError(path + ": write failed (disk full or not writable)");
  }
  commitTemporaryFile(tmp, path);
}

namespace {
// The folders checkWritable created, in the order made (parents first).
std::mutex created_mutex;
std::vector<std::filesystem::path> created_folders;
}  // namespace

void removeEmptyCreatedFolders() {
  const std::lock_guard<std::mutex> lock(created_mutex);
  for (auto it = created_folders.rbegin(); it != created_folders.rend(); ++it) {
    std::error_code ec;
    if (std::filesystem::is_empty(*it, ec) && !ec) std::filesystem::remove(*it, ec);
  }
  created_folders.clear();
}

void checkWritable(const std::string& path, bool create_directory) {
  checkTarget(path);
  const std::string dir = directoryOf(path);
  if (create_directory) {
    // The folders about to be made: dir and each missing parent.
    std::vector<std::filesystem::path> missing;
    std::error_code ec;
    for (std::filesystem::path p = std::filesystem::absolute(dir, ec).lexically_normal();
         !ec && !p.empty() && !std::filesystem::exists(p, ec); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw InputError(path + ": cannot create its directory " + dir + " (" + ec.message() + ")");
    const std::lock_guard<std::mutex> lock(created_mutex);
    created_folders.insert(created_folders.end(), missing.rbegin(), missing.rend());
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(path + ": directory " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(path + ": directory " + dir + " is not writable");
  if (::access(path.c_str(), F_OK) == 0 && ::access(path.c_str(), W_OK) != 0)
    throw InputError(path + ": exists and is not writable");
}

std::string readFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open file (" + why() + ")");
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, not a file");
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": not a regular file (a FIFO, device or socket)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
// The same file: the same inode when both exist, else the same path once links are resolved.
bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec))
    return std::filesystem::equivalent(a, b, ec) && !ec;
  std::error_code ea, eb;
  const auto ca = std::filesystem::weakly_canonical(a, ea),
             cb = std::filesystem::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}
}  // namespace

void refuseOverlappingFiles(const std::vector<NamedPath>& outputs,
                            const std::vector<NamedPath>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (out.path.empty()) continue;
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && sameFile(out.path, in.path))
        throw InputError(
            fmt::format("{} {} is the input {} {} of this call: an output never "
                        "replaces an input",
                        out.name, out.path, in.name, in.path));
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].path.empty() && sameFile(out.path, outputs[j].path))
        throw InputError(fmt::format("{} {} and {} {} are the same file: each output needs its own",
                                     outputs[j].name, outputs[j].path, out.name, out.path));
  }
}

void writeOutput(const std::string& path, const std::string& content) {
  checkWritable(path, true);
  writeFileAtomic(path, content);
}

}  // namespace talon
