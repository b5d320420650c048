#!/usr/bin/env bash
# The installed tree works on its own: `cmake --install` into a fresh prefix, then
#  1. a project outside Talon configures with find_package(talon), builds and plans one grasp
#     with the installed configs (TALON_DATA_DIR points at nothing else);
#  2. the installed program finds its data next to itself and plans;
#  3. the installed Python module imports from the prefix and plans.
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
test -f "$prefix/lib/cmake/talon/talonConfig.cmake"
test -f "$prefix/share/talon/config/robot.yaml"
test -f "$prefix/share/talon/models/prior-online.safetensors"

cmake -S "$source/tests/install/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j 2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$(TALON_DATA_DIR="$prefix/share/talon" "$work/consumer/consumer")
echo "$out"
grep -q "data root $prefix/share/talon" <<<"$out"

# The program of the installed tree reads the installed data (not the source tree's).
"$prefix/bin/talon" plan --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out "$work/t.json" >"$work/plan.log"
grep -q '"format": "talon-trajectory"' "$work/t.json"
"$prefix/bin/talon" config show robot >"$work/config.txt"
grep -q "$prefix/share/talon/config/robot.yaml" "$work/config.txt" || {
  echo "installed talon does not read $prefix/share/talon"; exit 1; }

if [ -d "$prefix/lib/python3/dist-packages/talon" ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import talon
assert talon.data_dir == '$prefix/share/talon', talon.data_dir
r = talon.Planner().plan([-1.5, 0.2, 0.5, 1.5, -0.3, 0.4], init='heuristic')
assert r.passed and r.usable, r
print('python from the prefix:', r)"
fi
echo "consumer test passed"
