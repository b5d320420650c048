#!/usr/bin/env bash
# The main job: installs the dependencies, builds Talon and shows the whole system on the
# default scene with the shipped models: the deployed planner (Online prior -> whole-body
# optimizer -> Execution-Aware Critic, retrying from fixed perturbations) plans the grasp, the
# MuJoCo simulator flies it in closed loop, and the results are written to out/demo/:
#   trajectory.json  the plan (talon plan --deploy)      trajectory.png  its picture
#   outcome.json     the rollout's outcome                rollout.png     tracking, gripper, object
#   log.csv          the rollout log (100 Hz)             frames/         rendered frames + contact sheet
#   view.html        the 3-D viewer page (open it in a browser; works offline)
# It also builds the Python module (build/python; examples/plan_and_fly.py, README "Python").
# With --mission NAME (collect-the-boxes or cycle-grasp, config/missions/) it flies that mission
# instead: every leg planned by the deployed planner of its task, all legs in one continuous
# MuJoCo flight, written to out/demo-mission-NAME/: mission.json (per leg: kind, success,
# offset at touch, planning time, calls, failure), mission.png (the flight from above and the
# offsets), view.html (the 3-D page: the legs coloured, the boxes moving), log.csv and
# frames/flight.png (eight rendered frames of the flight).
# With --moving it grasps a box riding a cart at 0.3 m/s that changes speed and heading once
# during the approach (config/scenes/moving.yaml), replanned at 50 Hz in the closed loop, and
# once more open loop for comparison: out/demo-moving/ (replanned) and out/demo-moving/open-loop/
# hold moving.json (outcome, every plan: latency, result, predicted grasp point), log.csv and
# view.html (the box moving, each replanned path fading).
# Usage: scripts/demo.sh [--mission NAME | --moving]   (from anywhere)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
mission=""
moving=""
if [[ $# -gt 0 ]]; then
  if [[ $1 == --mission && $# -eq 2 && -n $2 ]]; then
    mission=$2
  elif [[ $1 == --moving && $# -eq 1 ]]; then
    moving=1
  else
    echo "usage: scripts/demo.sh [--mission NAME | --moving]   (NAME: collect-the-boxes or cycle-grasp)" >&2
    exit 2
  fi
fi
"$repo/scripts/install-deps.sh"
jobs=$(nproc 2>/dev/null || echo 2)
# shellcheck source=build-flags.sh
source "$repo/scripts/build-flags.sh"
cmake -S "$repo" -B "$repo/build" "${TALON_BUILD_FLAGS[@]}" >/dev/null
cmake --build "$repo/build" -j "$jobs" --target talon talon_viewer_bundle talon_python
talon="$repo/build/bin/talon"
if [[ -n $mission ]]; then
  out="$repo/out/demo-mission-$mission"
  mkdir -p "$out"
  rm -rf "$out/frames"
  echo "== mission: $mission, every leg deployed, one continuous MuJoCo flight (seed 1)"
  "$talon" mission "$mission" --seed 1 --out "$out" --frames "$out/frames"
  /usr/bin/python3 "$repo/tools/frames_to_png.py" "$out/frames" --grid
  cat <<DONE

Written to $out/:
  mission.json      every leg: kind, success, offset at touch, planning time, calls, failure
  mission.png       the flight from above (end-effector path by commanded speed), offsets per leg
  view.html         open in a browser: the whole flight in 3-D, legs coloured, boxes moving
  log.csv           the whole flight at the reference rate
  frames/flight.png eight rendered frames of the flight
DONE
  exit 0
fi
if [[ -n $moving ]]; then
  out="$repo/out/demo-moving"
  echo "== moving: a box at 0.3 m/s with a mid-approach change, replanned at 50 Hz (seed 1)"
  "$talon" moving --condition 1 --seed 1 --speed 0.3 --change --out "$out"
  echo "== the same flight with one plan at the start (open loop: it misses the box)"
  "$talon" moving --condition 1 --seed 1 --speed 0.3 --change --open-loop --out "$out/open-loop"
  cat <<DONE

Written to $out/ (replanned) and $out/open-loop/ (one plan):
  moving.json   the outcome and every plan: latency, result, predicted grasp point
  log.csv       the flight at the reference rate
  view.html     open in a browser: the box moving, each replanned path fading
DONE
  exit 0
fi
out="$repo/out/demo"
mkdir -p "$out"
# Start 1.5 m before the grasp point (left, 0.5 m above it), end 1.5 m past it.
echo "== plan: the deployed planner on config/scenes/grasp.yaml"
"$talon" plan --deploy --scene "$repo/config/scenes/grasp.yaml" \
  --condition -1.5,0.2,0.5,1.5,-0.3,0.4 \
  --out "$out/trajectory.json" --plot "$out/trajectory.png"
echo "== fly: the MuJoCo closed loop (scene randomization seed 3)"
rm -rf "$out/frames"
"$talon" simulate "$out/trajectory.json" --seed 3 --out "$out/outcome.json" --log "$out/log.csv" \
  --plot "$out/rollout.png" --frames "$out/frames"
/usr/bin/python3 "$repo/tools/frames_to_png.py" "$out/frames"
echo "== view: the 3-D page"
"$talon" view "$out/trajectory.json" --rollout "$out/log.csv" --outcome "$out/outcome.json" \
  --title "Talon demo: deployed plan, flown in MuJoCo (seed 3)" --out "$out/view.html"
cat <<DONE

Written to $out/:
  trajectory.json, trajectory.png   the deployed plan and its picture
  outcome.json, log.csv, rollout.png the closed-loop rollout
  frames/rollout.png                 approach, touch and lift, rendered
  view.html                          open in a browser: scene, robot, planned and flown paths
DONE
