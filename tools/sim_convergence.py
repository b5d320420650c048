#!/usr/bin/python3
"""Label convergence of the simulator's numerical settings (issue 21 item 7): flies one fixed
set of rollouts under a reference settings file and under candidates, and prints for each the
share of rollouts whose labels (contact, lift, complete) equal the reference's, and the wall
time. The set: N conditions of seed 900, each planned from the Online prior and from the
heuristic (capped at tau_iter, so that failures of every kind occur), flown whether or not the
plan passed; simulator seed = scene index.

Usage: PYTHONPATH=build/python tools/sim_convergence.py [--save FILE] N REFERENCE.yaml CANDIDATE.yaml...
--save writes every settings file's labels to FILE (JSON), to compare runs of different builds.
"""
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import talon

args = sys.argv[1:]
save = None
if args and args[0] == "--save":
    save, args = args[1], args[2:]
n = int(args[0])
files = args[1:]
planners = [talon.Planner(sim=f) for f in files]
conditions = planners[0].sample_conditions(900, n)
jobs = [(k, init) for k in range(n) for init in ("prior", "heuristic")]


def labels(planner, job):
    k, init = job
    r = planner.plan(conditions[k], init=init)
    o = talon.simulate(r, seed=k, planner=planner, log=False).outcome
    return (o["contact"], o["lift"], o["complete"]), o["metrics"]["simulated_s"]


results = []
for f, p in zip(files, planners):
    p.plan(conditions[0])  # load the prior and compile the model before timing
    talon.simulate(p.plan(conditions[0]), seed=0, planner=p, log=False)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        out = list(pool.map(lambda j: labels(p, j), jobs))
    wall = time.perf_counter() - t0
    results.append((f, [o[0] for o in out], sum(o[1] for o in out), wall))
if save:
    with open(save, "w") as f:
        json.dump({name: lab for name, lab, _, _ in results}, f)
ref = results[0][1]
print(f"{len(jobs)} rollouts; reference {files[0]}")
print("| settings | labels equal to the reference | complete | simulated s | wall s | four-second rollouts/s |")
print("|---|---|---|---|---|---|")
for f, lab, sim_s, wall in results:
    same = sum(a == b for a, b in zip(lab, ref))
    complete = sum(l[2] for l in lab)
    print(f"| {f} | {same} / {len(lab)} ({100 * same / len(lab):.1f} %) | {complete} | {sim_s:.0f} | {wall:.1f} | {sim_s / 4 / wall:.1f} |")
