#!/usr/bin/python3
"""Draws a Talon trajectory file (talon plan --out): platform and end-effector paths in x-z and
x-y views with the tables, the object, the obstacles and the waypoints.

Usage: plot_trajectory.py traj.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def draw_primitive(ax, prim, axes, **style):
    c = np.array(prim["center_W_m"])
    h = np.array(prim["half_extents_m"])
    i, j = axes
    if prim["type"] == "sphere" or (prim["type"] == "cylinder" and j == 1):
        ax.add_patch(patches.Circle((c[i], c[j]), h[0], **style))
    else:
        ax.add_patch(patches.Rectangle((c[i] - h[i], c[j] - h[j]), 2 * h[i], 2 * h[j], **style))


def extent(prim):
    """The lower and upper corners of a primitive's box [m]."""
    c = np.array(prim["center_W_m"])
    h = np.array(prim["half_extents_m"])
    return c - h, c + h


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_trajectory.py traj.json out.png")
    with open(sys.argv[1]) as f:
        d = json.load(f)
    s = d["samples"]
    pb = np.array(s["p_b"])
    pe = np.array(s["p_e_W"])
    knots = d["knots"]
    kb = np.array([k["p_b"] for k in knots])
    ke = np.array([k["p_e_W"] for k in knots])
    g = np.array(d["grasp_point_W"])
    gw = d["grasp_waypoint"]

    # The side view (x-z) shows an obstacle solid only where the path crosses its y extent
    # within 0.3 m at the same x; one beside the path, in front or behind, is drawn dashed, so
    # that a path that passes beside a trunk does not seem to pass through it.
    pts = np.vstack([pb, pe])

    def beside(prim):
        lo_o, hi_o = extent(prim)
        at_x = pts[(pts[:, 0] >= lo_o[0]) & (pts[:, 0] <= hi_o[0])]
        if len(at_x) == 0:
            return True
        gap = np.maximum(lo_o[1] - at_x[:, 1], at_x[:, 1] - hi_o[1])
        return bool(gap.min() > 0.3)

    # The object (the grasp task) and the boxes of the condition (the gate's bars, the basket).
    objects = [d["scene"]["object"]] if "object" in d["scene"] else []
    bars = d.get("task_boxes", [])
    prims = d["scene"]["tables"] + d["scene"]["obstacles"] + objects
    fig, axes = plt.subplots(2, 1, figsize=(9, 8))
    for ax, (i, j, label) in zip(axes, [(0, 2, "z [m]"), (0, 1, "y [m]")]):
        for t in d["scene"]["tables"]:
            draw_primitive(ax, t, (i, j), facecolor="#c8b491", edgecolor="#7a6a4f", alpha=0.8)
        beside_drawn = False
        for o in d["scene"]["obstacles"]:
            if j == 2 and beside(o):
                draw_primitive(ax, o, (i, j), facecolor="none", edgecolor="#9aa5b1", ls="--",
                               lw=1, label=None if beside_drawn else "obstacle beside the path")
                beside_drawn = True
            else:
                draw_primitive(ax, o, (i, j), facecolor="#9aa5b1", edgecolor="#4a5561", alpha=0.8)
        for o in objects:
            draw_primitive(ax, o, (i, j), facecolor="#d9534f", edgecolor="#8b1e1a")
        for k, bar in enumerate(bars):
            c, a, h = np.array(bar["center_W_m"]), np.array(bar["axes_W"]), np.array(bar["half_m"])
            corners = [c + sum(s[m] * h[m] * a[m] for m in range(3))
                       for s in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3)]
            for p in range(8):
                for q in range(p + 1, 8):
                    if bin(p ^ q).count("1") == 1:  # an edge of the box
                        ax.plot([corners[p][i], corners[q][i]], [corners[p][j], corners[q][j]],
                                "-", color="#34495e", lw=1.2,
                                label="gate" if (k == 0 and p == 0 and q == 1) else None)
        if "path_W" in d.get("init", {}):  # the heuristic's search path (prior inits have none)
            path = np.array(d["init"]["path_W"])
            ax.plot(path[:, i], path[:, j], ":", color="0.5", lw=1, label="heuristic path")
        ax.plot(pb[:, i], pb[:, j], "-", color="#e67e22", lw=2, label="platform")
        ax.plot(pe[:, i], pe[:, j], "--", color="#f1c40f", lw=2, label="end effector")
        ax.plot(kb[1:-1, i], kb[1:-1, j], "D", color="#e67e22", ms=6, mec="k", label="platform waypoints")
        ax.plot(ke[1:-1, i], ke[1:-1, j], "o", color="#f1c40f", ms=6, mec="k", label="end-effector waypoints")
        gate = d["scene"].get("task") == "gate"
        ax.plot(ke[gw, i], ke[gw, j], "*", color="#2ecc71", ms=14, mec="k",
                label="end effector at the crossing" if gate else "grasp waypoint")
        ax.plot(g[i], g[j], "+", color="k", ms=12, mew=2,
                label="gate centre" if gate else "desired grasp point")
        if j == 2:
            ax.axhline(d["scene"]["ground_z_m"], color="0.3", lw=1)
        ax.set_ylabel(label)
        # The whole scene (every table and obstacle, each clipped to 5 m about the path) and the
        # path: nothing near the path is cut off, a wall beside it included.
        lo, hi = pts.min(axis=0) - 0.15, pts.max(axis=0) + 0.15
        for bar in bars:
            reach = np.abs(np.array(bar["axes_W"])).T @ np.array(bar["half_m"])
            lo = np.minimum(lo, np.array(bar["center_W_m"]) - reach - 0.05)
            hi = np.maximum(hi, np.array(bar["center_W_m"]) + reach + 0.05)
        for prim in prims:
            lo_p, hi_p = extent(prim)
            lo = np.minimum(lo, np.maximum(lo_p - 0.05, pts.min(axis=0) - 5.0))
            hi = np.maximum(hi, np.minimum(hi_p + 0.05, pts.max(axis=0) + 5.0))
        if j == 2:
            lo[2] = min(lo[2], d["scene"]["ground_z_m"] - 0.05)
        ax.set_xlim(lo[i], hi[i])
        ax.set_ylim(lo[j], hi[j])
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("x [m]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", fontsize=7, ncol=4, bbox_to_anchor=(0.5, 0.94))
    e = d["grasp_errors"]
    fig.suptitle(
        "J = %.1f (%s), %s, %d iterations, %.1f ms\n"
        "errors at t_g %.1f mm, %.3f m/s, %.2f deg; duration %.2f s"
        % (d["objective"], "passed" if d["passed"] else "not passed", d["status"], d["iterations"],
           d["solve_ms"], 1e3 * e["position_m"], e["velocity_m_s"], e["thrust_direction_deg"],
           s["t"][-1]),
        fontsize=9, y=0.995)
    fig.tight_layout(rect=(0, 0, 1, 0.88))
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
