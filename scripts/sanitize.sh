#!/usr/bin/env bash
# The sanitizer suite (`scripts/test.sh --sanitize` runs this): the whole CTest suite built with
# gcc, -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
# (CMake option TALON_SANITIZE) into <repo>/build-sanitize, benchmarks off. Any AddressSanitizer,
# LeakSanitizer or UndefinedBehaviorSanitizer report makes the process exit non-zero, so its
# test fails. The only suppressions are for the uninstrumented third-party libraries
# (tools/sanitizers/*.supp, each entry commented); Talon's own code is never suppressed.
# Not here: the Python module (an instrumented extension needs libasan preloaded into python)
# and the install test (its consumer links without the sanitizer runtime); the main suite has
# both.
# --fast (CI): the libraries and the talon program built with the sanitizers, and the
# command-line tests (CTest label `cli`: tests/apps/cli_test.cc and hostile_input_test.cc, every
# loader, writer and refusal of the program through the sanitized binary) without the two
# slowest (Online Evolution killed at every write, the MPI run), about a third of the build and
# a tenth of the test time of the whole suite; the whole suite runs here before a release and
# is recorded in docs/RELIABILITY.md, and the main suite runs every test every time.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build="$repo/build-sanitize"
fast=0
if [ "${1:-}" = "--fast" ]; then
  fast=1
elif [ $# -gt 0 ]; then
  echo "usage: scripts/sanitize.sh [--fast]" >&2
  exit 2
fi
supp="$repo/tools/sanitizers"
"$repo/scripts/install-deps.sh" --test
jobs=$(nproc 2>/dev/null || echo 2)

# The same options for the build (gtest_discover_tests runs every test program to list its
# tests) and for the tests, and for every program a test starts (the talon CLI).
# allocator_may_return_null=1: a forged HDF5 file (a flipped byte, re-sealed) makes libhdf5 ask
# malloc for a size its header claims (1 TB in Hdf5File.ForgedAttributesAreRefusedNotCrashed);
# glibc returns NULL, which libhdf5 reports as an error and Talon refuses the file, while ASan's
# allocator would abort the test instead. Every other report stays fatal.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_invalid_pointer_pairs=0:allocator_may_return_null=1:suppressions=$supp/asan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"

# Tests that start `mpirun` get this wrapper first on PATH: OpenMPI then keeps its components
# loaded (their frames stay named) and the ranks record full malloc stacks (OpenMPI has no frame
# pointers, so the fast unwinder stops at its first frame). Only then can lsan.supp match the
# blocks OpenMPI leaves allocated at exit by its libraries' names.
real_mpirun=$(command -v mpirun || true)
if [ -n "$real_mpirun" ]; then
  mkdir -p "$build/sanitizer-bin"
  {
    echo '#!/usr/bin/env bash'
    echo '# Written by scripts/sanitize.sh: mpirun for the sanitizer suite.'
    echo 'export OMPI_MCA_mca_base_component_disable_dlclose=1'
    echo 'export ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0"'
    echo "exec '$real_mpirun' \"\$@\""
  } >"$build/sanitizer-bin/mpirun"
  chmod +x "$build/sanitizer-bin/mpirun"
  export PATH="$build/sanitizer-bin:$PATH"
fi

start=$(date +%s)
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DTALON_SANITIZE=ON -DTALON_BUILD_BENCHMARKS=OFF -DTALON_BUILD_PYTHON=OFF
if [ "$fast" -eq 1 ]; then
  cmake --build "$build" -j "$jobs" --target talon apps_cli_test apps_hostile_input_test
else
  cmake --build "$build" -j "$jobs"
fi
built=$(date +%s)
cd "$build"
status=0
if [ "$fast" -eq 1 ]; then
  exclude='^(FaultInjection\.EvolveKilledAtEveryWrite|CliEvolve\.)'
  echo "sanitize --fast: the command-line tests (label cli), leaving out $exclude"
  ctest --output-on-failure -j "$jobs" -L '^cli$' -E "$exclude" || status=$?
else
  ctest --output-on-failure -j "$jobs" || status=$?
fi
done_at=$(date +%s)
echo "sanitize: build $((built - start)) s, ctest $((done_at - built)) s"
exit $status
