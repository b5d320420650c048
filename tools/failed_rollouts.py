#!/usr/bin/python3
"""Flies the passing Offline-prior and heuristic plans of 300 conditions (seed 900) and prints
each failed rollout: failure, detail, the object's highest rise and end position, the touch offset.

Usage: PYTHONPATH=build/python tools/failed_rollouts.py  (run from the repository root)
"""
import numpy as np, talon
pl = talon.Planner()
C = pl.sample_conditions(900, 300)
for init in ["models/prior-offline.safetensors", "heuristic"]:
    for k in range(300):
        r = pl.plan(C[k], init="heuristic" if init == "heuristic" else talon.Prior(init).predict(C[k]))
        if not r.passed: continue
        ro = talon.simulate(r, seed=k, planner=pl)
        if ro.complete: continue
        o = ro.outcome
        obj = ro.object; tg = r.grasp_time
        i = np.searchsorted(ro.t, tg)
        print(init.split('/')[-1][:14], k, o["failure"], "|", o.get("detail",""), "| object rise max %.1f mm, end xyz %s, ee offset at touch %.1f mm, scene offset %s yaw?" % (1e3*o["metrics"].get("object_lift_max_m",0), np.round(obj[-1],3), 1e3*o["metrics"].get("ee_offset_at_touch_m",0), o["scene"]["offset_m"]))
