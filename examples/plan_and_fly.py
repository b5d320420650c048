#!/usr/bin/env python3
"""Plan a grasp with the deployed planner, fly it in MuJoCo, and plot both.

From the repository root, after a build (scripts/demo.sh or scripts/test.sh):

    export PYTHONPATH=$PWD/build/python:/usr/lib/python3/dist-packages
    python3 examples/plan_and_fly.py            # writes out/example/

Written in cells (# %%) to run top to bottom, or cell by cell in an editor that knows them.
"""

# %% Imports and options
import argparse
import concurrent.futures
import os
import time

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import talon  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/example", help="output folder")
parser.add_argument("--seed", type=int, default=3, help="scene randomization seed")
parser.add_argument("--batch", type=int, default=8, help="sampled conditions for the pool demo")
args = parser.parse_args()
if args.seed < 0 or args.batch < 0:
    parser.error("--seed and --batch must be >= 0")
try:
    os.makedirs(args.out, exist_ok=True)
except OSError as e:
    parser.error(f"--out {args.out!r}: {e.strerror}")

# %% Load the planner (robot, scene, optimizer, heuristic; prior and critic on first use)
planner = talon.Planner()
print(planner)

# %% Plan one grasp: start 1.5 m before the grasp point, end 1.5 m past it (local frame)
c = np.array([-1.5, 0.2, 0.5, 1.5, -0.3, 0.4])
plan = planner.plan(c, init="prior", deploy=True)
d = plan.deployment
print(f"{plan}: {d['calls']} optimizer call(s), J {plan.J:.1f}, "
      f"total {d['timings_ms']['total']:.2f} ms, t_g {plan.grasp_time:.2f} s "
      f"of {plan.duration:.2f} s")
plan.save(os.path.join(args.out, "trajectory.json"))  # the file talon simulate / view read

# %% Fly it in the closed-loop simulator
rollout = talon.simulate(plan, seed=args.seed)
rollout.save_log(os.path.join(args.out, "log.csv"))
print(f"rollout: contact {rollout.contact}, lift {rollout.lift}, complete {rollout.complete}, "
      f"failure {rollout.failure}; tracking rms {1e3 * rollout.outcome['metrics']['tracking_rms_m']:.1f} mm")

# %% Plot: side view (x-z) of planned and flown paths, and the grasp over time
fig, (side, over_time) = plt.subplots(1, 2, figsize=(12, 4.5))
table = planner.scene["tables"][0]
tc, th = np.array(table["center_W_m"]), np.array(table["half_extents_m"])
side.add_patch(plt.Rectangle((tc[0] - th[0], tc[2] - th[2]), 2 * th[0], 2 * th[2],
                             color="0.85", label="table"))
side.plot(plan.platform[:, 0], plan.platform[:, 2], "b-", label="planned platform")
side.plot(plan.ee[:, 0], plan.ee[:, 2], "c-", label="planned end effector")
side.plot(rollout.p[:, 0], rollout.p[:, 2], "--", color="orange", label="flown platform")
side.plot(rollout.ee[:, 0], rollout.ee[:, 2], "--", color="red", label="flown end effector")
side.plot(rollout.object[:, 0], rollout.object[:, 2], "k:", label="object")
g = planner.grasp_point
side.plot(g[0], g[2], "k*", markersize=10, label="grasp point")
side.set_xlabel("x [m]")
side.set_ylabel("z [m]")
side.set_aspect("equal")
side.legend(fontsize=8, loc="lower left")
side.set_title("side view")

over_time.plot(rollout.t, rollout.object[:, 2] - rollout.object[0, 2], "k", label="object rise [m]")
over_time.plot(rollout.t, rollout.gripper / max(rollout.gripper.max(), 1e-9) * 0.1, "g",
               label="gripper closure (scaled)")
over_time.plot(rollout.t, np.linalg.norm(rollout.ee - rollout.ee_ref, axis=1), "r",
               label="end-effector error [m]")
over_time.axvline(plan.grasp_time, color="0.5", linestyle="--", label="t_g")
over_time.set_xlabel("trajectory time [s]")
over_time.legend(fontsize=8)
over_time.set_title(f"rollout seed {args.seed}: {'complete' if rollout.complete else rollout.failure}")
fig.tight_layout()
picture = os.path.join(args.out, "plan_and_fly.png")
fig.savefig(picture, dpi=110)
print(f"picture -> {picture}")

# %% Many conditions in a thread pool (planning and simulation release the GIL)
conditions = planner.sample_conditions(seed=7, count=args.batch)


def plan_and_fly(k):
    p = planner.plan(conditions[k], init="prior", deploy=True)
    return p, talon.simulate(p, seed=k, log=False)


t0 = time.monotonic()
with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
    results = list(pool.map(plan_and_fly, range(len(conditions))))
wall = time.monotonic() - t0
accepted = sum(bool(p.accepted) for p, _ in results)
complete = sum(r.complete for _, r in results)
print(f"{len(conditions)} sampled conditions: {accepted} accepted by the critic, {complete} "
      f"complete when flown ({wall:.1f} s wall)")
