#!/usr/bin/env bash
# Plans a fixed set of 200 conditions from the heuristic and from the shipped Online prior and
# writes one line per plan (init, condition, z) to OUT. Two builds' files compared with
# tools/compare_fingerprints.py show whether a change kept the planner's behaviour.
# Usage: tools/plan_fingerprint.sh TALON_BINARY OUT [extra plan options]
set -euo pipefail
talon=$1
out=$2
shift 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 - "$tmp/conditions.txt" <<'PY'
import random, sys
rng = random.Random(20261214)
with open(sys.argv[1], "w") as f:
    for _ in range(200):
        c = [rng.uniform(-2, -1), rng.uniform(-0.6, 0.6), rng.uniform(0.2, 0.8),
             rng.uniform(1, 2), rng.uniform(-0.6, 0.6), rng.uniform(0.2, 0.8)]
        f.write(",".join(f"{v:.17g}" for v in c) + "\n")
PY
: > "$out"
k=0
while read -r c; do
  for init in heuristic prior; do
    if "$talon" plan --condition="$c" --init "$init" --out "$tmp/t.json" "$@" > /dev/null 2>&1; then
      /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(json.dumps({"k":int(sys.argv[2]),"init":sys.argv[3],"z":j["z"],"objective":j["objective"]}))' \
        "$tmp/t.json" "$k" "$init" >> "$out"
    else
      echo "{\"k\":$k,\"init\":\"$init\",\"z\":null}" >> "$out"
    fi
  done
  k=$((k + 1))
done < "$tmp/conditions.txt"
echo "wrote $(wc -l < "$out") plans to $out"
