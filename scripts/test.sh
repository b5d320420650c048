#!/usr/bin/env bash
# The test command: installs the dependencies, configures, builds and runs every test.
# Usage: scripts/test.sh                 (from anywhere; builds into <repo>/build)
#        scripts/test.sh --sanitize      (the same suite built with AddressSanitizer and
#                                         UndefinedBehaviorSanitizer into <repo>/build-sanitize;
#                                         any sanitizer report fails its test; run before a
#                                         release and recorded in docs/RELIABILITY.md)
#        scripts/test.sh --sanitize-fast (CI's part of it: the sanitized program and its
#                                         command-line tests, scripts/sanitize.sh)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -gt 0 ]; then
  if [ "$1" = "--sanitize" ] && [ $# -eq 1 ]; then
    exec "$repo/scripts/sanitize.sh"
  fi
  if [ "$1" = "--sanitize-fast" ] && [ $# -eq 1 ]; then
    exec "$repo/scripts/sanitize.sh" --fast
  fi
  echo "usage: scripts/test.sh [--sanitize | --sanitize-fast]" >&2
  exit 2
fi
"$repo/scripts/install-deps.sh" --test
jobs=$(nproc 2>/dev/null || echo 2)
# shellcheck source=build-flags.sh
source "$repo/scripts/build-flags.sh"
cmake -S "$repo" -B "$repo/build" "${TALON_BUILD_FLAGS[@]}"
cmake --build "$repo/build" -j "$jobs"
cd "$repo/build"
ctest --output-on-failure -j "$jobs"
