#!/usr/bin/env bash
# The viewer end to end: plan the default grasp, fly it, write the viewer page with the
# rollout and a plan-only page, and check both in headless Chromium (check_viewer.py: the page
# loads without an error, and at t_g the rendered gripper is at the rendered object while at
# t = 0 it is not). Damaged inputs must be refused with exit code 2, never drawn.
# Usage: viewer_test.sh TALON_BINARY
set -euo pipefail
talon=$1
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$talon" plan --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out "$work/t.json" >"$work/plan.log"
"$talon" simulate "$work/t.json" --seed 3 --out "$work/o.json" --log "$work/log.csv" \
  >"$work/sim.log"
"$talon" view "$work/t.json" --rollout "$work/log.csv" --outcome "$work/o.json" \
  --out "$work/view.html"
"$talon" view "$work/t.json" --out "$work/plan.html"
/usr/bin/python3 "$here/check_viewer.py" "$work/view.html"
/usr/bin/python3 "$here/check_viewer.py" "$work/plan.html"

refused() {  # refused NAME ARGS...: talon view must exit 2 and name the problem
  local name=$1
  shift
  set +e
  "$talon" view "$@" --out "$work/$name.html" >"$work/$name.out" 2>&1
  local rc=$?
  set -e
  if [ $rc -ne 2 ] || [ -e "$work/$name.html" ]; then
    echo "talon view accepted $name (exit $rc):"
    cat "$work/$name.out"
    exit 1
  fi
}
head -c 2000 "$work/t.json" >"$work/cut.json"
refused truncated-trajectory "$work/cut.json"
sed 's/"z": \[/"z": [ 0.5,/' "$work/t.json" >"$work/z.json"
refused edited-trajectory "$work/z.json"
head -n 40 "$work/log.csv" | sed '$ s/,[^,]*$/,oops/' >"$work/bad.csv"
refused bad-log "$work/t.json" --rollout "$work/bad.csv"
refused missing-log "$work/t.json" --rollout "$work/none.csv"
echo "{" >"$work/bad.json"
refused bad-outcome "$work/t.json" --outcome "$work/bad.json"
echo '{"complete": null, "contact": true, "lift": true, "failure": "none"}' >"$work/null.json"
refused untyped-outcome "$work/t.json" --outcome "$work/null.json"
/usr/bin/python3 -c "print('{\"complete\":' + '[' * 100000 + ']' * 100000 + '}')" >"$work/deep.json"
refused deep-outcome "$work/t.json" --outcome "$work/deep.json"
# A plan of another scene, and the log of another trajectory.
"$talon" plan --scene "$here/../../config/scenes/clutter.yaml" \
  --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out "$work/clutter.json" >"$work/clutter.log" || true
test -f "$work/clutter.json"
refused other-scene "$work/clutter.json"
"$talon" plan --condition 1.2,-0.8,0.6,-1.4,0.5,0.5 --init heuristic --out "$work/other.json" >"$work/other.log"
"$talon" simulate "$work/other.json" --seed 2 --out "$work/oo.json" --log "$work/ol.csv" \
  >"$work/osim.log"
refused other-rollout "$work/t.json" --rollout "$work/ol.csv"
# Stop 31 (probes 290, 298): the outcome of another trajectory, and one whose labels contradict
# each other (complete without lift), were shown as the legend.
refused other-outcome "$work/t.json" --outcome "$work/oo.json"
sed 's/"lift": true/"lift": false/' "$work/o.json" >"$work/contradicting.json"
grep -q '"lift": false' "$work/contradicting.json"
refused contradicting-outcome "$work/t.json" --outcome "$work/contradicting.json"
cp "$work/log.csv" "$work/log.before"
set +e
"$talon" view "$work/t.json" --rollout "$work/log.csv" --out "$work/log.csv" >"$work/ow.out" 2>&1
rc=$?
set -e
if [ $rc -ne 2 ] || ! cmp -s "$work/log.csv" "$work/log.before"; then
  echo "talon view overwrote its input (exit $rc)"
  exit 1
fi
echo "viewer test passed"
