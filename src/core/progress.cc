#include "talon/core/progress.h"

#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <iostream>

namespace talon {

namespace {
std::atomic<bool> quiet_progress{false};

// Progress is for a person at a terminal: it is drawn when stderr is one, or when
// TALON_PROGRESS=1 asks for it (e.g. a job whose log is watched with tail -f). Output captured
// by a test, a pipe or a log file gets none unless asked.
bool progressWanted() {
  static const bool wanted = [] {
    const char* env = std::getenv("TALON_PROGRESS");
    if (env != nullptr && *env != '\0') return std::string(env) == "1";
    return isatty(STDERR_FILENO) == 1;
  }();
  return wanted;
}
}  // namespace

void Progress::setQuiet(bool quiet) {
  quiet_progress = quiet;
}

void Progress::operator()(int done, int total, const std::string& detail) {
  if (quiet_progress || !progressWanted()) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::cerr << fmt::format("\r{}: {}/{}, ETA {:.0f} s{}{}   ", label_, done, total,
                           done > 0 ? elapsed / done * (total - done) : 0.0,
                           detail.empty() ? "" : "; ", detail)
            << std::flush;
  printed_ = true;
}

Progress::~Progress() {
  if (printed_) std::cerr << "\n";
}

}  // namespace talon
