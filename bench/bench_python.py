#!/usr/bin/python3
"""Benchmark of the Python module: the cost of the binding and the parallelism the released GIL
gives. Plans (deployed planner) and rollouts per second, serial and with a thread pool, and the
wall time of plan() beside the C++ time it reports.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--plans 200] [--rollouts 40]

Medians of --repeats runs; the ratio parallel/serial is measured in the same run.
"""
import argparse
import concurrent.futures
import os
import statistics
import time

import talon


def rate(fn, items, workers):
    t0 = time.perf_counter()
    if workers == 1:
        for x in items:
            fn(x)
    else:
        with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(fn, items))
    return len(items) / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plans", type=int, default=200)
    ap.add_argument("--rollouts", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    a = ap.parse_args()
    planner = talon.Planner()
    conditions = list(planner.sample_conditions(seed=900, count=a.plans))
    planner.plan(conditions[0], deploy=True)  # loads the prior, the critic and the simulator
    plans = [planner.plan(c, deploy=True) for c in conditions[: a.rollouts]]
    flyable = [p for p in plans if p.planned]

    def one_plan(c):
        return planner.plan(c, deploy=True)

    def one_rollout(p):
        return talon.simulate(p, seed=1, log=False)

    rows = []
    for name, fn, items in [("deployed plans", one_plan, conditions),
                            ("rollouts", one_rollout, flyable)]:
        serial = [rate(fn, items, 1) for _ in range(a.repeats)]
        pooled = [rate(fn, items, a.workers) for _ in range(a.repeats)]
        rows.append((name, statistics.median(serial), statistics.median(pooled)))
    # Binding overhead: Python wall time of plan() minus the C++ total the result reports.
    overhead = []
    for c in conditions:
        t0 = time.perf_counter()
        r = planner.plan(c, deploy=True)
        wall_ms = 1e3 * (time.perf_counter() - t0)
        overhead.append(wall_ms - r.timings["deploy_total_ms"])
    print(f"talon {talon.__version__}, {a.workers} workers, medians of {a.repeats} runs")
    print("| work | serial [1/s] | thread pool [1/s] | ratio |")
    print("|---|---|---|---|")
    for name, s, p in rows:
        print(f"| {name} | {s:.1f} | {p:.1f} | {p / s:.2f} |")
    print(f"plan(): median wall time beyond the C++ total {statistics.median(overhead):.3f} ms "
          f"(delivery inspection, sampling, conversion)")


if __name__ == "__main__":
    main()
