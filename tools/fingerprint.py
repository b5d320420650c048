#!/usr/bin/env python3
"""Behaviour fingerprint of the planner and the simulator, for refactors that must not change
results (docs/ARCHITECTURE.md, "Behaviour fingerprint").

    fingerprint.py run OUT.json [--conditions 200] [--seed 4242] [--jobs 2]
    fingerprint.py compare BEFORE.json AFTER.json [--z-tolerance 1e-12]

`run` plans the same fixed conditions of the default scene with the heuristic, the Online prior,
the deployed planner and the Online prior under the learned grasping cost, flies every plan
(simulator seed = condition index), and writes for each plan: z, J, the per-term breakdown,
status, iterations, the pass test, the 1 ms inspection's verdict, the deployment's decision and
the rollout's outcome (every field `talon simulate --out` writes but the trajectory name).
`compare` reports every difference: z beyond the tolerance, anything else not bit for bit equal.
Exit status 0 when the two agree, 1 otherwise.

Needs the Python module on the path (PYTHONPATH=build/python:/usr/lib/python3/dist-packages).
"""
import argparse
import concurrent.futures
import hashlib
import json
import sys

METHODS = ("heuristic", "prior", "deploy", "prior_eac")


def plan_and_fly(talon, planner, c, index, method):
    if method == "heuristic":
        plan = planner.plan(c, init="heuristic")
    elif method == "prior":
        plan = planner.plan(c, init="prior")
    elif method == "deploy":
        plan = planner.plan(c, init="prior", deploy=True)
    else:
        plan = planner.plan(c, init="prior", grasp_cost="eac")
    row = {"index": index, "method": method, "condition": [float(v) for v in c],
           "status": plan.status, "planned": plan.planned}
    if not plan.planned:
        row["message"] = plan.message
        return row
    row.update({
        "z": [float(v) for v in plan.z],
        "z0": [float(v) for v in plan.z0],
        "J": plan.J,
        "penalty_J": plan.penalty_J,
        "terms": plan.terms,
        "iterations": plan.iterations,
        "passed": plan.passed,
        "usable": plan.usable,
        "failure": plan.failure,
        "accepted": plan.accepted,
        "grasp_errors": plan.grasp_errors,
        "grasp_time": plan.grasp_time,
    })
    if method == "deploy":
        d = plan.deployment
        row["deployment"] = {
            "accepted": d["accepted"], "accepted_call": d["accepted_call"], "calls": d["calls"],
            "tau_eac": d["tau_eac"],
            "attempts": [{k: v for k, v in a.items() if not k.endswith("_ms")}
                         for a in d["attempts"]]}
    rollout = talon.simulate(plan, seed=index, log=False)
    outcome = dict(rollout.outcome)
    outcome.pop("trajectory", None)
    row["outcome"] = outcome
    return row


def run(args):
    import talon
    planner = talon.Planner()
    conditions = planner.sample_conditions(seed=args.seed, count=args.conditions)
    jobs = [(k, m) for k in range(args.conditions) for m in METHODS]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(
            lambda job: plan_and_fly(talon, planner, conditions[job[0]], job[0], job[1]), jobs))
    text = json.dumps({"conditions": args.conditions, "seed": args.seed, "rows": rows},
                      sort_keys=True)
    with open(args.out, "w") as f:
        f.write(text + "\n")
    complete = sum(1 for r in rows if r.get("outcome", {}).get("complete"))
    print(f"{len(rows)} plans, {complete} complete; sha256 "
          f"{hashlib.sha256(text.encode()).hexdigest()[:16]} -> {args.out}")


def differences(a, b, path, z_tol, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'after' if k not in a else 'before'}")
            else:
                differences(a[k], b[k], f"{path}.{k}", z_tol, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} entries")
            return
        is_z = path.endswith(".z") or path.endswith(".z0")
        for i, (x, y) in enumerate(zip(a, b)):
            if is_z and isinstance(x, float) and isinstance(y, float):
                if abs(x - y) > z_tol:
                    out.append(f"{path}[{i}]: {x!r} vs {y!r}")
            else:
                differences(x, y, f"{path}[{i}]", z_tol, out)
    elif a != b and not (a != a and b != b):  # NaN equals NaN here
        out.append(f"{path}: {a!r} vs {b!r}")


def compare(args):
    with open(args.before) as f:
        before = json.load(f)
    with open(args.after) as f:
        after = json.load(f)
    out = []
    differences(before, after, "", args.z_tolerance, out)
    for line in out[:50]:
        print(line)
    rows = len(before.get("rows", []))
    if out:
        print(f"{len(out)} differences over {rows} plans")
        return 1
    print(f"identical: {rows} plans (z within {args.z_tolerance}, everything else bit for bit)")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("--conditions", type=int, default=200)
    r.add_argument("--seed", type=int, default=4242)
    r.add_argument("--jobs", type=int, default=2)
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    c.add_argument("--z-tolerance", type=float, default=1e-12)
    args = p.parse_args()
    if args.command == "run":
        run(args)
        return 0
    return compare(args)


if __name__ == "__main__":
    sys.exit(main())
