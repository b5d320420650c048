#!/usr/bin/env bash
# Rebuilds the place task's shipped models in models/place/ with the project's own pipeline
# (the grasp's, on config/scenes/place.yaml through --task place) and records the commands,
# their output and the data hash in models/place/MODELS.md: tau_J's calibration
# (config/place/optimizer.yaml), 5,000 offline places, the Offline prior, Online Evolution to
# 12,000 selected inputs, and the three initializations flown on 1,000 fresh conditions.
# No critic: flown from the priors the place fails rarely (see MODELS.md's last table), too
# rarely to learn its failures from. About 25 minutes on 2 cores.
# Usage: scripts/train-place.sh         (TALON=path: another build of the same commit)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"
cd "$repo"
export OPENBLAS_NUM_THREADS=1
mkdir -p models/place out/place
. "$repo/scripts/model-log.sh"  # run, transcript, $log
rm -rf out/place/prior-online.checkpoint
run "$talon" calibrate --task place --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --test penalties --write
run "$talon" dataset offline --task place --conditions 5000 --seed 100 --out models/place/offline-dataset.h5
run "$talon" train prior --data models/place/offline-dataset.h5 --out models/place/prior-offline.safetensors --seed 1
run "$talon" evolve --task place --from models/place/prior-offline.safetensors --selected 12000 \
  --out models/place/prior-online.safetensors --checkpoint out/place/prior-online.checkpoint
run "$talon" eval init --task place --methods heuristic,offline,online --conditions 1000 --seed 900 \
  --fly --out out/place/eval_init.json
hashes=$(grep -o 'fnv1a64:[0-9a-f]*' "$log" | awk '!seen[$0]++')
{
  echo "# Shipped models of the place task"
  echo
  echo "Produced by \`scripts/train-place.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "(\`--task place\`: config/scenes/place.yaml, config/place/optimizer.yaml). Never edited by hand."
  echo "The data hash is FNV-1a 64 over the offline dataset's c and u_star arrays, also stored in"
  echo "each model's metadata."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| offline-dataset.h5 | 5,000 heuristic -> optimizer places passing tau_J (seed 100) | $(echo "$hashes" | sed -n 1p) |"
  echo "| prior-offline.safetensors | Offline Supervised Learning on it (seed 1) | same |"
  echo "| prior-online.safetensors | Online Evolution from the Offline prior, 12,000 selected inputs (config/evolution.yaml) | from the same |"
  echo
  transcript
} > models/place/MODELS.md
rm -f "$log"
echo "wrote models/place/MODELS.md"
