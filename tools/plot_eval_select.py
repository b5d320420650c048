#!/usr/bin/python3
"""Plots `talon eval select`: complete success of each selection rule with its 95 % interval,
beside the paper's, and complete success against p90 planning time.

Usage: plot_eval_select.py select.json out.png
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
    rules = d["rules"]
    names = [r["rule"] for r in rules]
    ours = np.array([100 * r["complete"] for r in rules])
    lo = ours - np.array([100 * r["complete_ci"][0] for r in rules])
    hi = np.array([100 * r["complete_ci"][1] for r in rules]) - ours
    paper = np.array([np.nan if r["paper_complete_percent"] is None else r["paper_complete_percent"]
                      for r in rules], dtype=float)
    x = np.arange(len(rules))
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
    ax[0].bar(x - 0.2, ours, 0.4, yerr=[lo, hi], capsize=4, label="Talon (95 % interval)")
    ax[0].bar(x + 0.2, paper, 0.4, label="paper", alpha=0.6)
    ax[0].set_xticks(x)
    ax[0].set_xticklabels(names, rotation=15)
    ax[0].set_ylabel("complete success [%]")
    ax[0].set_title(f"Candidate coverage and selection ({d['scenes']} scenes)")
    ax[0].legend()
    ax[0].grid(axis="y", alpha=0.3)
    for i, r in enumerate(rules):
        ax[1].scatter(r["p90_planning_ms"], 100 * r["complete"], s=40)
        ax[1].annotate(f"{r['rule']} ({r['mean_calls']:.2f} calls)",
                       (r["p90_planning_ms"], 100 * r["complete"]), fontsize=8,
                       textcoords="offset points", xytext=(4, 4 - 12 * (i % 2)))
    ax[1].set_xlabel("p90 planning time per plan [ms] (one thread each)")
    ax[1].set_ylabel("complete success [%]")
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
