# The one build configuration of <repo>/build, sourced by scripts/demo.sh and scripts/test.sh:
# the demo and the tests configure the same folder with the same options, so running one after
# the other rebuilds nothing they share (with other options CMake would recompile everything).
# shellcheck shell=bash
TALON_BUILD_FLAGS=(-DCMAKE_BUILD_TYPE=Release -DTALON_WERROR=ON)
