/// @file
/// Progress of long work on stderr: "label: done/total, ETA s; detail", redrawn in place at
/// most every 0.2 s. Drawn only when stderr is a terminal or TALON_PROGRESS=1 (TALON_PROGRESS=0
/// never); silenced process-wide by Progress::setQuiet (`talon --quiet`).
#pragma once

#include <chrono>
#include <string>

namespace talon {

/// A progress line on stderr ("label: done/total, ETA s"), redrawn at most every 0.2 s.
class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)) {}
  ~Progress();
  /// Silences (or re-enables) every progress line of the process.
  static void setQuiet(bool quiet);
  /// Reports @p done of @p total, with an optional @p detail after it.
  void operator()(int done, int total, const std::string& detail = "");

 private:
  std::string label_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
  bool printed_ = false;
};

}  // namespace talon
