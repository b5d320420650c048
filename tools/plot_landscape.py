#!/usr/bin/python3
"""Draws the landscape study (talon experiment landscape): per progressive objective J^(k), the
distribution of final objectives relative to the best, and the end-effector paths (x-z) of the
most frequent local solutions.

Usage: plot_landscape.py landscape.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

NAMES = ["J(0): flight", "J(1): + position", "J(2): + velocity", "J(3): + orientation"]


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    fig, axes = plt.subplots(2, 4, figsize=(16, 7))
    for l, level in enumerate(d["levels"]):
        js = np.array([r["objective"] for r in level["runs"]])
        best = level["best_objective"]
        rel = np.clip((js - best) / abs(best), 1e-6, None)
        ax = axes[0, l]
        ax.hist(np.log10(rel), bins=40, color="#3b75af")
        ax.set_title("%s\n%d distinct solutions, %d/%d near best" % (
            NAMES[l], level["distinct_solutions"], level["near_best"], len(js)), fontsize=9)
        ax.set_xlabel("log10((J - J_best) / J_best)")
        ax.set_ylabel("runs")
        ax = axes[1, l]
        sols = sorted(level["solutions"][:6], key=lambda s: -s["count"])
        for k, s in enumerate(sols):
            if "path" not in s:
                continue
            pe = np.array(s["path"]["p_e_W"])
            pb = np.array(s["path"]["p_b"])
            c = plt.cm.viridis(k / max(1, len(sols) - 1))
            ax.plot(pe[:, 0], pe[:, 2], "-", color=c, lw=1.5, label="J=%.0f (%d runs)" % (s["objective"], s["count"]))
            ax.plot(pb[:, 0], pb[:, 2], ":", color=c, lw=1)
        ax.add_patch(plt.Rectangle((-0.3, 0.0), 0.6, 0.75, color="#c8b491"))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m] (solid: end effector, dotted: platform)")
        ax.legend(fontsize=6)
        ax.set_ylim(0.5, 2.0)
    fig.suptitle("Local solutions of %d random initializations, condition %s" % (d["initializations"], d["condition"]))
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
