#!/usr/bin/env bash
# Rebuilds the throw task's shipped models in models/throw/ with the project's own pipeline (the
# grasp's and the gate's, on config/scenes/throw.yaml through --task throw) and records the
# commands, their output and the data hashes in models/throw/MODELS.md: tau_J's calibration
# (config/throw/optimizer.yaml), 5,000 offline throws, the Offline prior, Online Evolution to
# 12,000 selected inputs, 1,500 scenes of critic labels (flown; release, entry, retention), the
# critic with its tau_EAC, and the two comparisons of the cross-task table: the three
# initializations flown on 1,000 fresh conditions, and Online against EAC deployed. About an
# hour on 2 cores; the label collection resumes after an interruption.
# Usage: scripts/train-throw.sh         (TALON=path: another build of the same commit)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"
cd "$repo"
export OPENBLAS_NUM_THREADS=1
mkdir -p models/throw out/throw
. "$repo/scripts/model-log.sh"  # run, transcript, $log
rm -rf out/throw/prior-online.checkpoint
run "$talon" calibrate --task throw --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --test penalties --write
run "$talon" dataset offline --task throw --conditions 5000 --seed 100 --out models/throw/offline-dataset.h5
run "$talon" train prior --data models/throw/offline-dataset.h5 --out models/throw/prior-offline.safetensors --seed 1
run "$talon" evolve --task throw --from models/throw/prior-offline.safetensors --selected 12000 \
  --out models/throw/prior-online.safetensors --checkpoint out/throw/prior-online.checkpoint
run "$talon" dataset critic --task throw --scenes 1500 --seed 300 --out out/throw/labels.h5
run "$talon" train critic --data out/throw/labels.h5 --out models/throw/critic.safetensors \
  --report out/throw/critic_quality.json
run "$talon" eval init --task throw --methods heuristic,offline,online --conditions 1000 --seed 900 \
  --fly --out out/throw/eval_init.json
run "$talon" eval select --task throw --conditions 1000 --seed 900 --out out/throw/eval_select.json
hashes=$(grep -o 'fnv1a64:[0-9a-f]*' "$log" | awk '!seen[$0]++')
{
  echo "# Shipped models of the throw task"
  echo
  echo "Produced by \`scripts/train-throw.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "(\`--task throw\`: config/scenes/throw.yaml, config/throw/optimizer.yaml). Never edited by hand."
  echo "The data hashes are FNV-1a 64 over the offline dataset's c and u_star arrays and over the"
  echo "label file's scene, c, z_star and labels columns, also stored in each model's metadata; the"
  echo "label file (out/throw/labels.h5) is not committed."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| offline-dataset.h5 | 5,000 heuristic -> optimizer throws passing tau_J (seed 100) | $(echo "$hashes" | sed -n 1p) |"
  echo "| prior-offline.safetensors | Offline Supervised Learning on it (seed 1) | same |"
  echo "| prior-online.safetensors | Online Evolution from the Offline prior, 12,000 selected inputs (config/evolution.yaml) | from the same |"
  echo "| critic.safetensors | EAC ensemble on 1,500 scenes of flown labels (release, entry, retention; seed 300), tau_EAC calibrated | $(echo "$hashes" | sed -n 2p) |"
  echo
  transcript
} > models/throw/MODELS.md
rm -f "$log"
echo "wrote models/throw/MODELS.md"
