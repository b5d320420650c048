#!/usr/bin/env bash
# The main job: installs the dependencies, builds Talon and plans a grasp on the default scene
# with the shipped defaults, writing the trajectory and its picture to out/.
# Usage: scripts/demo.sh            (from anywhere)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
"$repo/scripts/install-deps.sh"
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$repo" -B "$repo/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$repo/build" -j "$jobs" --target talon
mkdir -p "$repo/out"
# Start 1.5 m before the grasp point (left, 0.5 m above it), end 1.5 m past it.
"$repo/build/bin/talon" plan --scene "$repo/config/scenes/grasp.yaml" \
  --condition -1.5,0.2,0.5,1.5,-0.3,0.4 \
  --out "$repo/out/demo_trajectory.json" --plot "$repo/out/demo_trajectory.png"
