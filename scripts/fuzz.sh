#!/usr/bin/env bash
# Fuzzes Talon's parsers with the libFuzzer harnesses of fuzz/ (one per parser).
# Usage: scripts/fuzz.sh [--seconds N] [--no-build] [harness...]
#   --seconds N  run time of each harness (default 600)
#   --no-build   use build-fuzz/ as it is
#   harness      names as in fuzz/ without _fuzz.cc (default: all), e.g. scene_yaml prior
# Installs clang 16, libFuzzer and llvm-symbolizer if missing (install-deps.sh --fuzz), builds
# <repo>/build-fuzz (CMake TALON_FUZZ=ON: clang-16, -fsanitize=fuzzer,address,undefined, no
# LibTorch), then runs each harness with -max_total_time=N -timeout=10 -rss_limit_mb=2048 on
# its seed corpus fuzz/corpus/<harness>/ (read only) plus a working corpus
# build-fuzz/corpus/<harness>/ (kept between runs). Crash, timeout, leak and out-of-memory
# inputs go to build-fuzz/findings/<harness>/, logs to build-fuzz/logs/<harness>-<run>.log.
# Prints per harness the executions, the final coverage and whether anything was found; exits
# 1 if any harness found something (or failed to run).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build="$repo/build-fuzz"
seconds=600
do_build=1
harnesses=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds)
      [ $# -ge 2 ] || { echo "fuzz.sh: --seconds needs a value" >&2; exit 2; }
      seconds=$2
      shift 2
      ;;
    --no-build) do_build=0; shift ;;
    -h | --help) sed -n '2,14p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: --seconds must be a positive whole number (got '$seconds')" >&2
  exit 2
fi
all=()
for f in "$repo"/fuzz/*_fuzz.cc; do
  n=$(basename "$f" _fuzz.cc)
  all+=("$n")
done
if [ ${#harnesses[@]} -eq 0 ]; then harnesses=("${all[@]}"); fi
for h in "${harnesses[@]}"; do
  if [ ! -f "$repo/fuzz/${h}_fuzz.cc" ]; then
    echo "fuzz.sh: no harness '$h' (have: ${all[*]})" >&2
    exit 2
  fi
done

if [ "$do_build" -eq 1 ]; then
  "$repo/scripts/install-deps.sh" --fuzz
  # -O1 -g without NDEBUG: Talon's debug invariants (TALON_ASSERT) and Eigen's index checks
  # are on, so an out-of-range index aborts even where ASan cannot see it.
  CC=clang-16 CXX=clang++-16 cmake -S "$repo" -B "$build" -DTALON_FUZZ=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" >/dev/null
  targets=(fuzz_make_seeds)
  for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
  cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}"
fi

# Third-party libraries only (see the files); UBSan reports abort, so libFuzzer saves them.
# allocator_may_return_null: a C library (HDF5) asked for an absurd size by a corrupt file gets
# NULL, as it would from malloc outside ASan, and reports an error; C++ `new` in Talon still
# aborts on such a size, and Eigen's allocations then throw std::bad_alloc (a finding).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:allocator_may_return_null=1:suppressions=$repo/tools/sanitizers/asan.supp"
export LSAN_OPTIONS="suppressions=$repo/tools/sanitizers/lsan.supp:print_suppressions=0"
if [ -x /usr/lib/llvm-16/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-16/bin/llvm-symbolizer
fi
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=$repo/tools/sanitizers/ubsan.supp"

mkdir -p "$build/findings" "$build/logs" "$build/corpus"

# Seeds besides the committed fuzz/corpus/<harness>/: the shipped files as they are now, and
# inputs written by Talon's own writers in the current formats (fuzz/tools/make_seeds.cc:
# small priors and safetensors files, datasets, trajectory files of a real plan).
# Per run (runs may share build-fuzz/, e.g. two at once on the two cores): seeds and logs.
run_id="$(date +%Y%m%dT%H%M%S)-$$"
staged="$build/seeds-$run_id"
mkdir -p "$staged"
trap 'rm -rf "$staged"' EXIT
stage() {  # stage HARNESS FILE...
  local h=$1
  shift
  mkdir -p "$staged/$h"
  cp "$@" "$staged/$h/"
}
stage scene_yaml "$repo"/config/scenes/*.yaml
stage robot_yaml "$repo/config/robot.yaml"
stage optimizer_yaml "$repo/config/optimizer.yaml"
stage sim_yaml "$repo/config/sim.yaml"
stage heuristic_yaml "$repo/config/heuristic.yaml"
stage evolution_yaml "$repo"/config/evolution*.yaml
stage critic "$repo/models/critic.safetensors"
if [ -x "$build/fuzz/fuzz_make_seeds" ]; then
  "$build/fuzz/fuzz_make_seeds" "$staged" >"$build/logs/make_seeds-$run_id.log" 2>&1 ||
    echo "fuzz.sh: warning: fuzz_make_seeds failed (see $build/logs/make_seeds-$run_id.log)" >&2
fi
scratch_base=${TMPDIR:-}
if [ -z "$scratch_base" ]; then
  if [ -d /dev/shm ] && [ -w /dev/shm ]; then scratch_base=/dev/shm; else scratch_base=/tmp; fi
fi
summary=()
found_any=0
for h in "${harnesses[@]}"; do
  bin="$build/fuzz/fuzz_$h"
  seeds="$repo/fuzz/corpus/$h"
  work="$build/corpus/$h"
  findings="$build/findings/$h"
  log="$build/logs/$h-$run_id.log"
  mkdir -p "$work" "$findings"
  if [ ! -x "$bin" ]; then
    summary+=("$(printf '%-16s %s' "$h" "NOT BUILT ($bin)")")
    found_any=1
    continue
  fi
  dict=()
  if [ -f "$repo/fuzz/dict/$h.dict" ]; then dict=("-dict=$repo/fuzz/dict/$h.dict"); fi
  seed_dirs=()
  if [ -d "$seeds" ]; then seed_dirs+=("$seeds"); fi
  if [ -d "$staged/$h" ]; then seed_dirs+=("$staged/$h"); fi
  before=$(find "$findings" -type f | wc -l)
  # A scratch folder per run: the harness's input files (TMPDIR) and the working directory,
  # so relative paths inside an input resolve there; removed afterwards even after a crash.
  scratch=$(mktemp -d "$scratch_base/talon-fuzz-run.XXXXXX")
  echo "fuzz.sh: $h for ${seconds} s (log $log)"
  rc=0
  (cd "$scratch" && TMPDIR="$scratch" "$bin" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/" "${dict[@]}" \
    "$work" "${seed_dirs[@]}") >"$log" 2>&1 || rc=$?
  rm -rf "$scratch"
  after=$(find "$findings" -type f | wc -l)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -aE '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  if [ "$rc" -eq 0 ] && [ "$after" -eq "$before" ]; then
    result="nothing found"
  else
    found_any=1
    newest=$(ls -t "$findings" 2>/dev/null | head -1)
    result="FOUND (exit $rc, $((after - before)) new file(s); newest: findings/$h/$newest; see $log)"
  fi
  summary+=("$(printf '%-16s execs %-10s exec/s %-6s cov %-6s ft %-6s corpus %-12s %s' \
    "$h" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result")")
done

echo
echo "fuzz.sh: ${seconds} s per harness"
printf '%s\n' "${summary[@]}"
exit $found_any
