#!/usr/bin/env bash
# The test command: installs the dependencies, configures, builds and runs every test.
# Usage: scripts/test.sh            (from anywhere; builds into <repo>/build)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
"$repo/scripts/install-deps.sh"
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$repo" -B "$repo/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$repo/build" -j "$jobs"
cd "$repo/build"
ctest --output-on-failure -j "$jobs"
