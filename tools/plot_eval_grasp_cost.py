#!/usr/bin/python3
"""Plots `talon eval grasp-cost` (Q5): (a) complete success, median optimization time and
iterations of the PVO and EAC grasping costs beside the paper's; (b) the per-head scores of both
trajectories for recoveries and harms; (c) the feature-group contributions to the score change.

Usage: plot_eval_grasp_cost.py grasp_cost.json out.png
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
    fig, ax = plt.subplots(1, 4, figsize=(20, 5), gridspec_kw={"width_ratios": [1, 1, 1.3, 2]})
    names = ["PVO", "EAC cost"]
    runs = [d["pvo"], d["eac"]]
    ours = np.array([100 * r["complete"]["rate"] for r in runs])
    lo = ours - np.array([100 * r["complete"]["ci"][0] for r in runs])
    hi = np.array([100 * r["complete"]["ci"][1] for r in runs]) - ours
    paper = [d["paper"]["pvo_complete_percent"], d["paper"]["eac_complete_percent"]]
    x = np.arange(2)
    ax[0].bar(x - 0.2, ours, 0.4, yerr=[lo, hi], capsize=4, label="Talon (95 % interval)")
    ax[0].bar(x + 0.2, paper, 0.4, alpha=0.6, label="paper")
    ax[0].set_xticks(x)
    ax[0].set_xticklabels(names)
    ax[0].set_ylabel("complete success [%]")
    ax[0].set_title(f"(a) {d['scenes']} scenes: {d['recovered']} recovered, {d['harmed']} harmed")
    ax[0].legend(fontsize=8)
    ax[0].grid(axis="y", alpha=0.3)
    ms = [r["median_solve_ms"] for r in runs]
    it = [r["median_iterations"] for r in runs]
    ax[1].bar(x - 0.2, ms, 0.4, label="median solve [ms]")
    ax[1].bar(x + 0.2, it, 0.4, label="median iterations")
    ax[1].set_xticks(x)
    ax[1].set_xticklabels(names)
    ax[1].set_title("(a) optimization (paper 49.79 -> 36.42 ms, 137 -> 113 it.)", fontsize=9)
    ax[1].legend(fontsize=8)
    ax[1].grid(axis="y", alpha=0.3)
    classes = d["classes"]
    if classes:
        heads = ["contact", "lift", "complete"]
        w = 0.8 / len(heads)
        cx = np.arange(len(classes))
        for h, name in enumerate(heads):
            delta = [c["eac_scores"][h] - c["pvo_scores"][h] for c in classes]
            ax[2].bar(cx + (h - 1) * w, delta, w, label=name)
        ax[2].set_xticks(cx)
        ax[2].set_xticklabels(
            [c["class"].replace("recovered from ", "rec. ").replace("_", " ") +
             f"\n({c['scenes']})" for c in classes], fontsize=7, rotation=20)
        ax[2].set_ylabel("score change EAC - PVO (log sigmoid of l~)")
        ax[2].set_title("(b) per-head score change")
        ax[2].legend(fontsize=8)
        ax[2].grid(axis="y", alpha=0.3)
        groups = list(classes[0]["mean_contribution"].keys())
        gy = np.arange(len(groups))
        w = 0.8 / len(classes)
        for i, c in enumerate(classes):
            ax[3].barh(gy + (i - (len(classes) - 1) / 2) * w,
                       [c["mean_contribution"][g] for g in groups], w, label=c["class"])
        ax[3].set_yticks(gy)
        ax[3].set_yticklabels(groups, fontsize=7)
        ax[3].invert_yaxis()
        ax[3].set_xlabel("mean contribution to the score change (integrated gradients)")
        ax[3].set_title("(c) feature groups")
        ax[3].legend(fontsize=7)
        ax[3].grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)


if __name__ == "__main__":
    main()
