#!/usr/bin/python3
"""Plots `talon experiment waypoints`: per boundary configuration (columns), the optimized
platform (solid) and end-effector (dashed) paths in x-z for 3 / 5 / 7 intermediate waypoints
(rows), faded where the tested part of J exceeds tau_J.

Usage: plot_waypoints.py waypoints.json out.png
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
    runs = d["runs"]
    conds = sorted({r["condition"] for r in runs})
    counts = sorted({r["intermediate_waypoints"] for r in runs})
    g = d["grasp_point_W"]
    fig, axes = plt.subplots(len(counts), len(conds), figsize=(5 * len(conds), 3.2 * len(counts)),
                             squeeze=False)
    for r in runs:
        ax = axes[counts.index(r["intermediate_waypoints"])][conds.index(r["condition"])]
        if not r["planned"]:
            ax.set_title("no initialization")
            continue
        alpha = 1.0 if r["passed"] else 0.25
        p = np.array(r["platform_W"])
        e = np.array(r["end_effector_W"])
        ax.plot(p[:, 0], p[:, 2], color="tab:blue", alpha=alpha, label="platform")
        ax.plot(e[:, 0], e[:, 2], "--", color="tab:red", alpha=alpha, label="end effector")
        ax.plot(g[0], g[2], "k*", ms=9)
        ax.set_title(f"condition {r['condition']}, {r['intermediate_waypoints']} waypoints: "
                     f"J {r['objective']:.0f}{'' if r['passed'] else ' (> tau_J)'}", fontsize=9)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)


if __name__ == "__main__":
    main()
