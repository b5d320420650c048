#!/usr/bin/env bash
# Rebuilds the moving task's shipped models in models/moving/ with the project's own pipeline
# (the grasp's, on config/scenes/moving.yaml through --task moving) and records the commands,
# their output and the data hash in models/moving/MODELS.md: tau_J's calibration
# (config/moving/optimizer.yaml), 5,000 offline grasps of moving objects (speeds 0-0.5 m/s,
# any heading: the condition's two velocity entries), the Offline prior, Online Evolution to
# 12,000 selected inputs, and the three initializations compared on 1,000 fresh conditions
# (optimized, not flown: `talon eval moving` flies them, open loop and replanned).
# No critic (docs/DECISIONS.md, "Moving objects"). About 25 minutes on 2 cores.
# Usage: scripts/train-moving.sh         (TALON=path: another build of the same commit)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"
cd "$repo"
export OPENBLAS_NUM_THREADS=1
mkdir -p models/moving out/moving
. "$repo/scripts/model-log.sh"  # run, transcript, $log
rm -rf out/moving/prior-online.checkpoint
run "$talon" calibrate --task moving --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --test penalties --write
run "$talon" dataset offline --task moving --conditions 5000 --seed 100 --out models/moving/offline-dataset.h5
run "$talon" train prior --data models/moving/offline-dataset.h5 --out models/moving/prior-offline.safetensors --seed 1
run "$talon" evolve --task moving --from models/moving/prior-offline.safetensors --selected 12000 \
  --out models/moving/prior-online.safetensors --checkpoint out/moving/prior-online.checkpoint
run "$talon" eval init --task moving --methods heuristic,offline,online --conditions 1000 --seed 900 \
  --out out/moving/eval_init.json
hashes=$(grep -o 'fnv1a64:[0-9a-f]*' "$log" | awk '!seen[$0]++')
{
  echo "# Shipped models of the moving task"
  echo
  echo "Produced by \`scripts/train-moving.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "(\`--task moving\`: config/scenes/moving.yaml, config/moving/optimizer.yaml). Never edited by hand."
  echo "The data hash is FNV-1a 64 over the offline dataset's c and u_star arrays, also stored in"
  echo "each model's metadata."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| offline-dataset.h5 | 5,000 heuristic -> optimizer moving grasps passing tau_J (seed 100) | $(echo "$hashes" | sed -n 1p) |"
  echo "| prior-offline.safetensors | Offline Supervised Learning on it (seed 1) | same |"
  echo "| prior-online.safetensors | Online Evolution from the Offline prior, 12,000 selected inputs (config/evolution.yaml) | from the same |"
  echo
  transcript
} > models/moving/MODELS.md
rm -f "$log"
echo "wrote models/moving/MODELS.md"
