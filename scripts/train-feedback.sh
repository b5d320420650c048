#!/usr/bin/env bash
# Rebuilds the priors of the Q3 experiment (where execution feedback is introduced; paper
# subsec:execution_feedback_placement) with the project's own pipeline, from the shipped Offline
# and Online priors: Online Evolution with the execution gate (`talon evolve --gate execution`,
# every elite flown in the simulator and kept only when it completes).
#   GSD  : from the Online prior, config/feedback/gsd.yaml (3,000 selected inputs)
#   RIR  : from the Online prior, recovery only, config/feedback/rir.yaml (500)
#   EGJE : from the Offline prior, config/evolution.yaml, 3,000 selected (a quarter of Online
#          Evolution's 12,000: a gated round from the Offline prior takes ~30 s here)
# About an hour on 2 cores; each run resumes from its checkpoint after an interruption.
# Records the commands and their output in the "Q3 priors" section of models/MODELS.md.
# Usage: scripts/train-feedback.sh        (TALON=path: another build of the same commit)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
talon="${TALON:-$repo/build/bin/talon}"
cd "$repo"
export OPENBLAS_NUM_THREADS=1
. "$repo/scripts/model-log.sh"  # run, transcript, $log
run "$talon" evolve --from models/prior-online.safetensors --evolution config/feedback/gsd.yaml \
  --gate execution --out models/prior-gsd.safetensors
run "$talon" evolve --from models/prior-online.safetensors --evolution config/feedback/rir.yaml \
  --gate execution --recovery-only --out models/prior-rir.safetensors
run "$talon" evolve --from models/prior-offline.safetensors --selected 3000 --gate execution \
  --out models/prior-egje.safetensors
section=$(mktemp)
{
  echo "## Q3 priors"
  echo
  echo "Produced by \`scripts/train-feedback.sh\` on $(date -u +%Y-%m-%d) with talon $("$talon" --version | cut -d' ' -f2)"
  echo "from the shipped priors above (their data hash, fnv1a64 of the offline dataset, is carried in"
  echo "each model's metadata with the source model and the gate). \`talon eval feedback\` compares them."
  echo
  hash() { grep -ao '"data_hash": *"fnv1a64:[0-9a-f]*' "models/$1" | grep -o 'fnv1a64:[0-9a-f]*' | head -1; }
  echo "| file | what | data hash |"
  echo "|---|---|---|"
  echo "| prior-gsd.safetensors | GSD: Online prior + gated evolution on fresh conditions (seed 2), K 4, sigma 0.2, 3,000 selected | $(hash prior-gsd.safetensors) |"
  echo "| prior-rir.safetensors | RIR: Online prior finetuned on recovered conditions (seed 3), K 8, sigma 0.5, 500 selected | $(hash prior-rir.safetensors) |"
  echo "| prior-egje.safetensors | EGJE: Offline prior + gated Online Evolution (config/evolution.yaml), 3,000 selected (Online Evolution: 12,000) | $(hash prior-egje.safetensors) |"
  echo
  transcript
} > "$section"
"$repo/scripts/replace-section.sh" models/MODELS.md "Q3 priors" "$section"
rm -f "$log" "$section"
echo "wrote models/prior-{gsd,rir,egje}.safetensors and the Q3 priors section of models/MODELS.md"
