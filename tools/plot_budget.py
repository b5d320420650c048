#!/usr/bin/python3
"""Plots `talon eval budget`: pass rate (with its 95 % interval) and median J of each
initializer against the optimizer's iteration cap tau_iter (log scale).

Usage: plot_budget.py budget.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for m in d["methods"]:
        rows = [r for r in d["rows"] if r["method"] == m]
        caps = [r["cap"] for r in rows]
        rate = [100.0 * r["passed"] / r["conditions"] for r in rows]
        lo = [100.0 * r["pass_wilson95"][0] for r in rows]
        hi = [100.0 * r["pass_wilson95"][1] for r in rows]
        line, = a.plot(caps, rate, "o-", label=m)
        a.fill_between(caps, lo, hi, color=line.get_color(), alpha=0.2)
        b.plot(caps, [r["median_objective"] for r in rows], "o-", label=m)
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_xlabel("iteration cap tau_iter")
        ax.grid(alpha=0.3)
    a.set_ylabel("passed [%]")
    b.set_ylabel("median J (planned)")
    a.legend()
    fig.suptitle(f"planning budget: {d['conditions']} conditions, seed {d['seed']}")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
