#!/usr/bin/python3
"""Plots `talon eval feedback` (Q3): success of each design with its 95 % interval beside the
paper's, and the paired recoveries (right: analytical and physical) and harms (left) against
the Online reference.

Usage: plot_eval_feedback.py feedback.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    rows = d["designs"]
    names = [r["design"] for r in rows]
    ours = np.array([100 * r["complete"] for r in rows])
    lo = ours - np.array([100 * r["complete_ci"][0] for r in rows])
    hi = np.array([100 * r["complete_ci"][1] for r in rows]) - ours
    paper = [r["paper"]["success_percent"] if "paper" in r else d["paper_online_percent"]
             for r in rows]
    x = np.arange(len(rows))
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
    ax[0].bar(x - 0.2, ours, 0.4, yerr=[lo, hi], capsize=4, label="Talon (95 % interval)")
    ax[0].bar(x + 0.2, paper, 0.4, alpha=0.6, label="paper")
    ax[0].set_xticks(x)
    ax[0].set_xticklabels(names)
    ax[0].set_ylabel("complete success [%]")
    ax[0].set_title(f"Execution feedback placement ({d['scenes']} scenes)")
    ax[0].legend(fontsize=8)
    ax[0].grid(axis="y", alpha=0.3)
    rest = rows[1:]
    y = np.arange(len(rest))
    ax[1].barh(y, [-r["harmed"] for r in rest], color="tab:red", label="harmed")
    ax[1].barh(y, [r["recovered_analytical"] for r in rest], color="tab:blue",
               label="recovered (analytical)")
    ax[1].barh(y, [r["recovered_physical"] for r in rest],
               left=[r["recovered_analytical"] for r in rest], color="tab:green",
               label="recovered (physical)")
    ax[1].set_yticks(y)
    ax[1].set_yticklabels([r["design"] for r in rest])
    ax[1].axvline(0, color="k", lw=0.8)
    ax[1].set_xlabel(f"scenes against {d['reference']}")
    ax[1].legend(fontsize=8)
    ax[1].grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
