#include "fuzz_input.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "talon/core/error.h"

namespace talon::fuzz {

namespace {

std::string makeFolder() {
  std::vector<std::string> bases;
  if (const char* t = std::getenv("TMPDIR"); t != nullptr && *t != '\0') bases.emplace_back(t);
  bases.emplace_back("/dev/shm");
  bases.emplace_back("/tmp");
  for (const std::string& base : bases) {
    std::string pattern = base + "/talon-fuzz-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (mkdtemp(buffer.data()) != nullptr) return std::string(buffer.data());
  }
  std::fprintf(stderr, "fuzz: cannot create a temporary folder (TMPDIR, /dev/shm, /tmp)\n");
  std::abort();
}

void removeFolder() {
  std::error_code ignored;
  std::filesystem::remove_all(inputFolder(), ignored);
}

}  // namespace

const std::string& inputFolder() {
  static const std::string folder = [] {
    std::string f = makeFolder();
    return f;
  }();
  static const bool registered = [] { return std::atexit(removeFolder) == 0; }();
  (void)registered;
  return folder;
}

std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::string path = inputFolder() + "/" + name;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    std::fprintf(stderr, "fuzz: cannot write %s: %s\n", path.c_str(), std::strerror(errno));
    std::abort();
  }
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      std::fprintf(stderr, "fuzz: writing %s failed: %s\n", path.c_str(), std::strerror(errno));
      std::abort();
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return path;
}

bool fixChecksum(std::string* bytes, const std::string& message) {
  const std::string stored_tag = "stored ", content_tag = ", content ";
  const std::size_t a = message.find("checksum mismatch (" + stored_tag);
  if (a == std::string::npos) return false;
  const std::size_t s0 = a + std::string("checksum mismatch (").size() + stored_tag.size();
  const std::size_t s1 = message.find(content_tag, s0);
  if (s1 == std::string::npos) return false;
  const std::size_t c0 = s1 + content_tag.size();
  const std::size_t c1 = message.find(')', c0);
  if (c1 == std::string::npos) return false;
  std::string stored = message.substr(s0, s1 - s0);
  const std::string content = message.substr(c0, c1 - c0);
  if (stored.size() >= 2 && stored.front() == '\'' && stored.back() == '\'')
    stored = stored.substr(1, stored.size() - 2);  // "stored 'X'" (the file seal of datasets)
  if (stored.empty() || stored.size() != content.size() || stored == content) return false;
  bool replaced = false;
  for (std::size_t at = bytes->find(stored); at != std::string::npos;
       at = bytes->find(stored, at + content.size())) {
    bytes->replace(at, stored.size(), content);
    replaced = true;
  }
  return replaced;
}

void violated(const std::string& what) {
  std::fprintf(stderr, "fuzz: invariant violated: %s\n", what.c_str());
  std::abort();
}

void loadResealing(const std::uint8_t* data, std::size_t size, const std::string& name,
                   int attempts, bool reseal, const std::function<void(const std::string&)>& load) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const std::string path =
        writeInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), name);
    try {
      load(path);
      return;
    } catch (const InputError& e) {
      if (!reseal || !fixChecksum(&bytes, e.what())) return;
    }
  }
}

}  // namespace talon::fuzz
