#!/usr/bin/python3
"""Plots `talon experiment cross-task`: per method, the Tilted Gate's cost and iterations as a
change against the heuristic (ours and the paper's, whose cost scale differs from our J), and
the Throw's success (95 % intervals) and iterations beside the paper's.

Usage: plot_cross_task.py cross_task.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def number(v):
    return np.nan if v is None else float(v)


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    paper = {r["method"]: r for r in d["paper"]}
    methods = ["heuristic", "offline", "online"]
    gate = d["gate"]["methods"]
    throw = d["throw"]["methods"]
    eac = d["throw"]["eac"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.3))
    x = np.arange(len(methods))

    # Gate: cost and iterations relative to the heuristic [%].
    for k, (key, pkey, label) in enumerate([("mean_objective", "gate_cost_1e4", "cost"),
                                            ("mean_iterations", "gate_iterations", "iterations")]):
        ours = np.array([gate[m][key]["mean"] for m in methods])
        theirs = np.array([number(paper[m][pkey]) for m in methods])
        ax[0].bar(x + (k - 0.5) * 0.4 - 0.1, 100 * (ours / ours[0] - 1), 0.2,
                  label=f"Talon {label}")
        ax[0].bar(x + (k - 0.5) * 0.4 + 0.1, 100 * (theirs / theirs[0] - 1), 0.2, alpha=0.5,
                  label=f"paper {label}")
    ax[0].set_xticks(x)
    ax[0].set_xticklabels(methods)
    ax[0].set_ylabel("change against the heuristic [%]")
    ax[0].set_title(f"Tilted Gate ({d['gate']['conditions']} conditions)")
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].legend(fontsize=8)
    ax[0].grid(axis="y", alpha=0.3)

    # Throw: success with intervals.
    names = methods + ["eac"]
    rates = [throw[m]["success"] for m in methods] + [eac["success"]]
    ours = np.array([100 * r["rate"] for r in rates])
    lo = ours - np.array([100 * r["wilson95"][0] for r in rates])
    hi = np.array([100 * r["wilson95"][1] for r in rates]) - ours
    theirs = np.array([number(paper[m]["throw_success_percent"]) for m in names])
    xt = np.arange(len(names))
    ax[1].bar(xt - 0.2, ours, 0.4, yerr=[lo, hi], capsize=4, label="Talon (95 % interval)")
    ax[1].bar(xt + 0.2, theirs, 0.4, alpha=0.5, label="paper")
    ax[1].set_xticks(xt)
    ax[1].set_xticklabels(names)
    ax[1].set_ylabel("throw success (retention) [%]")
    ax[1].set_title(f"Throw ({d['throw']['conditions']} conditions; EAC {eac['scenes']} scenes)")
    ax[1].legend(fontsize=8)
    ax[1].grid(axis="y", alpha=0.3)

    # Throw: iterations (EAC: per scene, over its calls).
    its = [throw[m]["mean_iterations"]["mean"] for m in methods] + [eac["mean_iterations_per_scene"]]
    ptheirs = np.array([number(paper[m]["throw_iterations"]) for m in names])
    ax[2].bar(xt - 0.2, its, 0.4, label="Talon")
    ax[2].bar(xt + 0.2, ptheirs, 0.4, alpha=0.5, label="paper")
    ax[2].set_xticks(xt)
    ax[2].set_xticklabels(names)
    ax[2].set_ylabel("optimizer iterations (EAC: per scene, all calls)")
    ax[2].set_title("Throw: iterations")
    ax[2].legend(fontsize=8)
    ax[2].grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
