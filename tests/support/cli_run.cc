#include "cli_run.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>

namespace talon::test {

// TALON_TEST_BINARY runs the suite against another build (e.g. an older commit, to see the
// hostile-input tests fail there).
std::string talonBinary() {
  const char* other = std::getenv("TALON_TEST_BINARY");
  return other != nullptr && *other != '\0' ? other : TALON_BINARY;
}

namespace {
CliRun runCommand(const std::string& command);
}  // namespace

CliRun runTalon(const std::string& args, int timeout_s, const std::string& environment) {
  return runCommand((environment.empty() ? "" : "env " + environment + " ") + "timeout -s KILL " +
                    std::to_string(timeout_s) + " " + talonBinary() + " " + args + " 2>&1");
}

CliRun runTalonOnAFullDisk(const std::string& args, long free_bytes, int timeout_s) {
  const std::string limit = std::to_string(free_bytes);
  return runCommand("trap '' XFSZ; timeout -s KILL " + std::to_string(timeout_s) +
                    " prlimit --fsize=" + limit + ":" + limit + " " + talonBinary() + " " + args +
                    " 2>&1");
}

namespace {
CliRun runCommand(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 256> buf{};
  while (pipe != nullptr && fgets(buf.data(), buf.size(), pipe) != nullptr)
    out += buf.data();
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  if (WIFEXITED(status)) return {WEXITSTATUS(status), out};
  return {128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0), out};
}
}  // namespace

std::string inTemp(std::string args, const TempDir& tmp) {
  for (std::size_t at = args.find("@/"); at != std::string::npos; at = args.find("@/", at))
    args.replace(at, 2, tmp.path() + "/");
  return args;
}

int countLines(const std::string& s) {
  int n = 0;
  for (char c : s)
    n += (c == '\n');
  return n;
}

}  // namespace talon::test
