#!/usr/bin/env bash
# The installed tree works on its own: `cmake --install` into a fresh prefix, then
#  1. a project outside Talon configures with find_package(talon), builds and plans one grasp,
#     reading the installed configs without being told where they are (TALON_DATA_DIR unset:
#     the config registers PREFIX/share/talon; the source tree is still on this machine, so a
#     fallback to it would show in the printed data root);
#  2. the installed program finds its data next to itself, plans and writes a viewer page
#     (the installed bundle; the build tree's is hidden for that run);
#  3. the installed Python module imports from the prefix, reads the prefix's data and plans.
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR [python]
set -euo pipefail
build=$1
source=$2
want_python=${3:-}
unset TALON_DATA_DIR
work=$(mktemp -d)
bundle="$build/web/viewer.bundle.js"
restore() {
  if [ -f "$work/bundle.hidden" ]; then mv "$work/bundle.hidden" "$bundle"; fi
  rm -rf "$work"
}
trap restore EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
test -f "$prefix/lib/cmake/talon/talonConfig.cmake"
test -f "$prefix/share/talon/config/robot.yaml"
test -f "$prefix/share/talon/models/prior-online.safetensors"
test -f "$prefix/share/talon/web/viewer.bundle.js"

cmake -S "$source/tests/install/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j 2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$("$work/consumer/consumer")
echo "$out"
grep -q "data root $prefix/share/talon" <<<"$out"

# The program of the installed tree reads the installed data and the installed viewer files.
"$prefix/bin/talon" plan --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out "$work/t.json" >"$work/plan.log"
grep -q '"format": "talon-trajectory"' "$work/t.json"
"$prefix/bin/talon" config show robot >"$work/config.txt"
grep -q "$prefix/share/talon/config/robot.yaml" "$work/config.txt" || {
  echo "installed talon does not read $prefix/share/talon"; exit 1; }
if [ -f "$bundle" ]; then mv "$bundle" "$work/bundle.hidden"; fi
"$prefix/bin/talon" view "$work/t.json" --out "$work/view.html" >"$work/view.log"
restore_bundle() { if [ -f "$work/bundle.hidden" ]; then mv "$work/bundle.hidden" "$bundle"; fi; }
restore_bundle
grep -q "talon-data" "$work/view.html"

if [ "$want_python" = python ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import talon
assert talon.data_dir == '$prefix/share/talon', talon.data_dir
assert talon.__file__.startswith('$prefix'), talon.__file__
r = talon.Planner().plan([-1.5, 0.2, 0.5, 1.5, -0.3, 0.4], init='heuristic')
assert r.passed and r.usable, r
print('python from the prefix:', r)"
fi
echo "consumer test passed"
