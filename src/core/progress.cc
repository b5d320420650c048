#include "talon/core/progress.h"

#include <fmt/format.h>

#include <atomic>
#include <iostream>

namespace talon {

namespace {
std::atomic<bool> quiet_progress{false};
}  // namespace

void Progress::setQuiet(bool quiet) {
  quiet_progress = quiet;
}

void Progress::operator()(int done, int total, const std::string& detail) {
  if (quiet_progress) return;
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
