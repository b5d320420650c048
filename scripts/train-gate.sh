#!/usr/bin/env bash
# Rebuilds the gate task's shipped models in models/gate/ with the project's own pipeline (the
# grasp's, scripts/train-models.sh, on config/scenes/gate.yaml through --task gate) and records
# the commands, their output and the data hash in models/gate/MODELS.md: tau_J's calibration
# (config/gate/optimizer.yaml), 5,000 offline trajectories, the Offline prior, Online
# Evolution to 12,000 selected inputs and the comparison of the three initializations on 1,000
# fresh conditions. About 15 minutes on 2 cores.
# Usage: scripts/train-gate.sh
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"  # TALON=path: another build of the same commit
cd "$repo"
export OPENBLAS_NUM_THREADS=1
mkdir -p models/gate
. "$repo/scripts/model-log.sh"  # run, transcript, $log
rm -rf out/gate/prior-online.checkpoint
run "$talon" calibrate --task gate --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --test penalties --write
run "$talon" dataset offline --task gate --conditions 5000 --seed 100 --out models/gate/offline-dataset.h5
run "$talon" train prior --data models/gate/offline-dataset.h5 --out models/gate/prior-offline.safetensors --seed 1
run "$talon" evolve --task gate --from models/gate/prior-offline.safetensors --selected 12000 \
  --out models/gate/prior-online.safetensors --checkpoint out/gate/prior-online.checkpoint
run "$talon" eval init --task gate --methods heuristic,offline,online --conditions 1000 --seed 900 \
  --out out/gate/eval_init.json
{
  echo "# Shipped models of the gate task"
  echo
  echo "Produced by \`scripts/train-gate.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "(\`--task gate\`: config/scenes/gate.yaml, config/gate/optimizer.yaml). Never edited by hand. The"
  echo "data hash is FNV-1a 64 over the dataset's c and u_star arrays"
  echo "(\`talon::learn::TrajectoryDataset::hash\`), also stored in each model's metadata."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| offline-dataset.h5 | 5,000 heuristic -> optimizer gate crossings passing tau_J (seed 100) | $(grep -o 'fnv1a64:[0-9a-f]*' "$log" | head -1) |"
  echo "| prior-offline.safetensors | Offline Supervised Learning on it (seed 1) | same |"
  echo "| prior-online.safetensors | Online Evolution from the Offline prior, 12,000 selected inputs (config/evolution.yaml) | from the same |"
  echo
  transcript
} > models/gate/MODELS.md
rm -f "$log"
echo "wrote models/gate/MODELS.md"
