/// @file
/// Runs the `talon` program for end-to-end tests: stdout and stderr together, the exit code,
/// and a time limit (a hang is a failure, reported as exit code 124 by timeout(1)).
#pragma once

#include <string>

#include "temp_dir.h"

namespace talon::test {

struct CliRun {
  int exit_code;
  std::string out;  // stdout and stderr together
};

/// Runs `talon @p args` (a shell command line) with @p timeout_s; @p environment (e.g.
/// "TALON_KILL_AT_WRITE=3") is set for the program only.
CliRun runTalon(const std::string& args, int timeout_s = 300, const std::string& environment = "");

/// Runs `talon @p args` as on a disk with @p free_bytes left: no file it writes may grow beyond
/// that (RLIMIT_FSIZE via prlimit(1); SIGXFSZ ignored, so a write fails with EFBIG as a full
/// disk's with ENOSPC).
CliRun runTalonOnAFullDisk(const std::string& args, long free_bytes, int timeout_s = 300);

/// "@/" in @p args stands for the folder of @p tmp.
std::string inTemp(std::string args, const TempDir& tmp);

/// Number of '\n' in @p s.
int countLines(const std::string& s);

/// The path of the talon binary under test.
std::string talonBinary();

}  // namespace talon::test
