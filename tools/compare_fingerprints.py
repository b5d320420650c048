#!/usr/bin/python3
"""Compares two files of tools/plan_fingerprint.sh: the largest |z_a - z_b| per initializer."""
import json
import sys


def load(path):
    with open(path) as f:
        return {(r["k"], r["init"]): r for r in map(json.loads, f)}


a, b = load(sys.argv[1]), load(sys.argv[2])
tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-12
worst = {}
mismatch = 0
for key, ra in a.items():
    rb = b.get(key)
    if rb is None or (ra["z"] is None) != (rb["z"] is None):
        mismatch += 1
        continue
    if ra["z"] is None:
        continue
    d = max(abs(x - y) for x, y in zip(ra["z"], rb["z"]))
    worst[key[1]] = max(worst.get(key[1], 0.0), d)
    mismatch += d > tol
for init, d in sorted(worst.items()):
    print(f"{init}: max |dz| = {d:.3g}")
print(f"{len(a)} plans, {mismatch} differ by more than {tol:g}")
sys.exit(1 if mismatch else 0)
