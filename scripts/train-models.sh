#!/usr/bin/env bash
# Rebuilds the shipped models in models/ with the project's own pipeline and records the
# commands and data hashes in models/MODELS.md. Scale: the paper's (5,000 offline
# trajectories, 12,000 selected inputs), after tau_J's calibration; about 6 minutes on 2 cores, then the critic
# (scripts/train-critic.sh, about 30 minutes more).
# Usage: scripts/train-models.sh
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"  # TALON=path: another build of the same commit
cd "$repo"
export OPENBLAS_NUM_THREADS=1
. "$repo/scripts/model-log.sh"  # run, transcript, $log
rm -rf models/prior-online.safetensors.checkpoint
# tau_J first: the dataset keeps the trajectories that pass it (writes config/optimizer.yaml).
run "$talon" calibrate --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --write
run "$talon" dataset offline --conditions 5000 --seed 100 --out models/offline-dataset.h5
run "$talon" train prior --data models/offline-dataset.h5 --out models/prior-offline.safetensors --seed 1
run "$talon" evolve --from models/prior-offline.safetensors --selected 12000 --out models/prior-online.safetensors \
  --checkpoint models/prior-online.safetensors.checkpoint
run "$talon" eval init --methods heuristic,offline,online --conditions 1000 --seed 900 --out out/eval_init/eval_init.json
{
  echo "# Shipped models"
  echo
  echo "Produced by \`scripts/train-models.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)."
  echo "Never edited by hand. The data hash is FNV-1a 64 over the dataset's c and u_star arrays"
  echo "(\`talon::learn::TrajectoryDataset::hash\`), also stored in each model's metadata."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| offline-dataset.h5 | 5,000 heuristic -> optimizer trajectories passing tau_J (seed 100) | $(grep -o 'fnv1a64:[0-9a-f]*' "$log" | head -1) |"
  echo "| prior-offline.safetensors | Offline Supervised Learning on it (seed 1) | same |"
  echo "| prior-online.safetensors | Online Evolution from the Offline prior, 12,000 selected inputs (config/evolution.yaml) | from the same |"
  echo "| prior-online.safetensors.checkpoint/ | the evolution's last checkpoint (replay buffer, state); not committed, made again by the script | — |"
  echo
  echo "Other tasks' models have their own MODELS.md beside them (models/gate/MODELS.md,"
  echo "\`scripts/train-gate.sh\`)."
  echo
  transcript
} > models/MODELS.md
rm -f "$log"
echo "wrote models/MODELS.md"
# The critic and the Q3 priors depend on the priors: rebuild them (and their sections of
# MODELS.md) from them.
TALON="$talon" "$repo/scripts/train-critic.sh"
TALON="$talon" "$repo/scripts/train-feedback.sh"
