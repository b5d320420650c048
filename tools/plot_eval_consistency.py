#!/usr/bin/python3
"""Plots `talon eval consistency` (Q4), the panels of the paper's consistency figure:
(a) Frechet response to waypoint (one column per intermediate waypoint, one line per coordinate)
and duration perturbations per method, (b) maximum responses, (c) nearby-condition medoid paths
in x-z with the 10-90 % normal band (drawn at twice its width), (d) optimized vs quadratic-model
paths of five development examples, (e) reconstruction errors and (f) timing errors on the
fresh conditions.

Usage: plot_eval_consistency.py consistency.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COORDS = ["p_x", "p_y", "p_z", "Dp_ex", "Dp_ey", "Dp_ez"]


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    methods = list(d["methods"].keys())
    colors = {m: c for m, c in zip(methods, ["tab:gray", "tab:blue", "tab:red"])}
    pos = 1e3 * np.array(d["position_deltas_m"])
    dur = 100 * np.array(d["duration_deltas"])
    nw = len(next(iter(d["methods"].values()))["sensitivity"]["waypoint_grid_m"])
    fig = plt.figure(figsize=(22, 13))
    gs = fig.add_gridspec(3, max(nw + 1, 6))
    # (a): response averaged over the six coordinates per waypoint (coordinates dashed)
    for w in range(nw + 1):
        ax = fig.add_subplot(gs[0, w])
        for m in methods:
            s = d["methods"][m]["sensitivity"]
            if w < nw:
                grid = 1e3 * np.array(s["waypoint_grid_m"][w], dtype=float)
                ax.plot(pos, np.nanmean(grid, axis=0), color=colors[m], label=m)
                for c in range(6):
                    ax.plot(pos, grid[c], color=colors[m], alpha=0.25, lw=0.7)
            else:
                ax.plot(dur, 1e3 * np.array(s["duration_m"], dtype=float), color=colors[m],
                        label=m)
        ax.set_title(f"(a) waypoint {w + 1}" if w < nw else "(a) durations")
        ax.set_xlabel("perturbation [mm]" if w < nw else "perturbation [%]")
        if w == 0:
            ax.set_ylabel("Frechet to unperturbed [mm]")
            ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    # (b)
    ax = fig.add_subplot(gs[1, 0])
    x = np.arange(len(methods))
    ax.bar(x - 0.2, [1e3 * d["methods"][m]["sensitivity"]["max_position_response_m"]
                     for m in methods], 0.4, label="waypoints")
    ax.bar(x + 0.2, [1e3 * d["methods"][m]["sensitivity"]["max_duration_response_m"]
                     for m in methods], 0.4, label="durations")
    ax.set_xticks(x)
    ax.set_xticklabels(methods)
    ax.set_ylabel("max response [mm]")
    ax.set_title("(b) maximum responses")
    ax.legend(fontsize=7)
    # (c)
    ax = fig.add_subplot(gs[1, 1:3])
    for m in methods:
        nb = d["methods"][m]["nearby"]
        if "medoid_W" not in nb:
            continue
        p = np.array(nb["medoid_W"])
        t = np.gradient(p[:, [0, 2]], axis=0)
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
        n = np.stack([-t[:, 1], t[:, 0]], axis=1)
        lo = 2 * np.array(nb["normal_p10_m"])[:, None] * n
        hi = 2 * np.array(nb["normal_p90_m"])[:, None] * n
        xz = p[:, [0, 2]]
        ax.plot(xz[:, 0], xz[:, 1], color=colors[m], label=m)
        poly = np.concatenate([xz + lo, (xz + hi)[::-1]])
        ax.fill(poly[:, 0], poly[:, 1], color=colors[m], alpha=0.2)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("(c) nearby conditions: medoid and 10-90 % normal band (x2)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7)
    # (d)
    for i, m in enumerate(methods):
        ax = fig.add_subplot(gs[2, i])
        for e in d["methods"][m]["across"].get("examples", []):
            a = np.array(e["optimized_W"])
            b = np.array(e["quadratic_W"])
            line, = ax.plot(a[:, 0], a[:, 2], lw=1.2)
            ax.plot(b[:, 0], b[:, 2], "--", color=line.get_color(), lw=1.0)
        ax.set_title(f"(d) {m}: optimized (solid), quadratic model (dashed)", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    # (e, f)
    for k, (key_c, key_q, title, unit, scale) in enumerate([
            ("frechet_constant_m", "frechet_quadratic_m", "(e) reconstruction error", "m", 1),
            ("timing_constant_s", "timing_quadratic_s", "(f) max timing error", "s", 1)]):
        ax = fig.add_subplot(gs[1, 3 + k])
        data, labels = [], []
        for m in methods:
            a = d["methods"][m]["across"]
            if key_c in a:
                data += [scale * np.array(a[key_c]), scale * np.array(a[key_q])]
                labels += [f"{m}\nconst", f"{m}\nquad"]
        if data:
            ax.boxplot(data, labels=labels)
        ax.set_ylabel(f"[{unit}]")
        ax.set_title(title)
        ax.tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)


if __name__ == "__main__":
    main()
