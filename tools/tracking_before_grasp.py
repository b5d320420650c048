#!/usr/bin/python3
"""Per-rollout worst end-effector tracking error 0.3-0.8 s before t_g over N Online plans of seed
900 (the phase where pads clip table edges): the percentiles that justify pad_margin_m.

Usage: PYTHONPATH=build/python tools/tracking_before_grasp.py N
"""
import numpy as np, talon, sys
planner = talon.Planner()
errs_pre, errs_all = [], []
n = int(sys.argv[1])
C = planner.sample_conditions(900, n)
for k in range(n):
    c = C[k]
    r = planner.plan(c)
    if not r.passed: continue
    ro = talon.simulate(r, seed=k, planner=planner)
    t = ro.t; e = np.linalg.norm(ro.ee - ro.ee_ref, axis=1)
    tg = r.grasp_time
    m = (t >= tg - 0.8) & (t <= tg - 0.3)
    errs_pre.append(e[m].max())
print("rollouts", len(errs_pre))
for q in (50, 90, 95, 99):
    print(f"p{q} of the per-rollout max ee tracking error 0.3-0.8 s before t_g: {1e3*np.percentile(errs_pre, q):.1f} mm")
