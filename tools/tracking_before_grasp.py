#!/usr/bin/python3
"""End-effector tracking error 0.3-0.8 s before t_g (the phase where open pads pass table edges)
over N Online plans of seed 900 (simulator seed = scene index): per rollout the worst error as a
whole, horizontally and vertically; their percentiles justify pad_margin_m (docs/DECISIONS.md).

Usage: PYTHONPATH=build/python tools/tracking_before_grasp.py N
"""
import sys

import numpy as np
from online_rollouts import passing_online_rollouts

worst = {"3-D": [], "horizontal": [], "vertical": []}
for r, ro in passing_online_rollouts(int(sys.argv[1])):
    e = ro.ee - ro.ee_ref
    m = (ro.t >= r.grasp_time - 0.8) & (ro.t <= r.grasp_time - 0.3)
    worst["3-D"].append(np.linalg.norm(e[m], axis=1).max())
    worst["horizontal"].append(np.linalg.norm(e[m, :2], axis=1).max())
    worst["vertical"].append(np.abs(e[m, 2]).max())
print("rollouts", len(worst["3-D"]))
for name, v in worst.items():
    print(f"{name:>10}: " + ", ".join(f"p{q} {1e3 * np.percentile(v, q):.1f}" for q in (50, 90, 95, 99)) + " mm")
