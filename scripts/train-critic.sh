#!/usr/bin/env bash
# Rebuilds the shipped critic, models/critic.safetensors, with the project's own pipeline:
# label collection at the `small` scale (3,000 scenes x 8 candidates, flown; about 30 min on
# 2 cores, resumable: run it again after an interruption) and the ensemble training with the
# tau_EAC calibration; records the commands, the data hash and the held-out quality in the
# "Critic" section of models/MODELS.md. The labels stay in out/critic/ (36 MB, not committed;
# the command makes them again, identically).
# Usage: scripts/train-critic.sh        (TALON=path: another build of the same commit)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"
cd "$repo"
export OPENBLAS_NUM_THREADS=1
mkdir -p out/critic
. "$repo/scripts/model-log.sh"  # run, transcript, $log
run "$talon" dataset critic --scale small --seed 300 --out out/critic/labels-small.h5
run "$talon" train critic --data out/critic/labels-small.h5 --out models/critic.safetensors \
  --report out/critic/quality.json
cp out/critic/quality.png docs/figures/critic_quality.png
section=$(mktemp)
{
  echo "## Critic"
  echo
  echo "Produced by \`scripts/train-critic.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "from the shipped priors above. The data hash is FNV-1a 64 over the label file's scene, c,"
  echo "z_star and labels columns (\`talon::experiments::LabelDataset::hash\`), also in the model's"
  echo "metadata; the label file itself (out/critic/labels-small.h5) is not committed."
  echo
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| critic.safetensors | EAC ensemble, 3 x 90-64-32-3, tau_EAC calibrated (config/critic.yaml) | $(grep -o 'fnv1a64:[0-9a-f]*' "$log" | head -1) |"
  echo
  transcript
} > "$section"
# Replace the Critic section of MODELS.md (up to the next section).
"$repo/scripts/replace-section.sh" models/MODELS.md "Critic" "$section"
rm -f "$log" "$section"
echo "wrote models/critic.safetensors and the Critic section of models/MODELS.md"
