#!/usr/bin/python3
"""Post-grasp platform tracking: per-rollout worst |p - p_ref| from t_g to the end of the
reference over N Online plans of seed 900 (simulator seed = scene index), only rollouts that
hold the object. Issue 21 item 4 asks for p95 <= 3 cm.

Usage: PYTHONPATH=build/python tools/tracking_after_grasp.py N
"""
import sys

import numpy as np
from online_rollouts import passing_online_rollouts

worst_post, worst_pre = [], []
for r, ro in passing_online_rollouts(int(sys.argv[1])):
    if not ro.outcome["contact"]:
        continue
    t = ro.t
    e = np.linalg.norm(ro.p - ro.p_ref, axis=1)
    tg, T = r.grasp_time, r.duration
    post = (t >= tg) & (t <= T)
    pre = (t >= 0) & (t < tg)
    worst_post.append(e[post].max())
    worst_pre.append(e[pre].max())
print("rollouts with contact", len(worst_post))
for q in (50, 90, 95, 99):
    print(f"p{q}: worst platform error after t_g {1e3*np.percentile(worst_post, q):.1f} mm, "
          f"before t_g {1e3*np.percentile(worst_pre, q):.1f} mm")
