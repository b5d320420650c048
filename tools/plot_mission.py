#!/usr/bin/python3
"""Pictures of a mission (issue 24).

  plot_mission.py mission.json log.csv out.png
      talon mission: the world from above (tables, the collection box, trees, where each object
      started and ended), the flown end-effector path coloured by the commanded platform speed
      (the paper's panel b), each leg's key point numbered; beside it each leg's offset at touch
      (grasps) and the placed box's offset from its target (places), the paper's panel d.
  plot_mission.py eval.json out.png
      talon eval mission: per leg, the offsets over all runs (points) and the legs' success.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402


def draw_world(ax, doc):
    for table in doc["world"]["tables"]:
        (cx, cy, _), (hx, hy, _) = table["center_W_m"], table["half_extents_m"]
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="#b08050", alpha=0.6, lw=0))
    for solid in doc["world"]["obstacles"]:
        (cx, cy, _), (r, _, _) = solid["center_W_m"], solid["half_extents_m"]
        if solid["type"] == "box":
            hy = solid["half_extents_m"][1]
            ax.add_patch(Rectangle((cx - r, cy - hy), 2 * r, 2 * hy, color="#557755", alpha=0.7))
        else:
            ax.add_patch(Circle((cx, cy), r, color="#2e7d32", alpha=0.8))
    colours = plt.cm.tab10.colors
    for i, (name, o) in enumerate(doc["objects"].items()):
        c = colours[i % len(colours)]
        ax.plot(*o["start_W_m"][:2], "s", mfc="none", mec=c, ms=7)
        ax.plot(*o["end_W_m"][:2], "s", color=c, ms=5, label=f"{name}: start (open), end")


def mission_picture(doc, log_path, out):
    d = np.genfromtxt(log_path, delimiter=",", names=True)
    t = d["t"]
    keep = t >= 0.0
    p = np.stack([d["p_ref_x"], d["p_ref_y"], d["p_ref_z"]], axis=1)
    speed = np.linalg.norm(np.gradient(p, t, axis=0), axis=1)
    ee = np.stack([d["ee_x"], d["ee_y"]], axis=1)[keep]
    fig, (a, b) = plt.subplots(1, 2, figsize=(14, 6), gridspec_kw={"width_ratios": [1.6, 1]})
    draw_world(a, doc)
    segments = np.stack([ee[:-1], ee[1:]], axis=1)
    lines = LineCollection(segments, cmap="viridis", linewidths=2)
    lines.set_array(speed[keep][:-1])
    a.add_collection(lines)
    fig.colorbar(lines, ax=a, label="commanded platform speed [m/s]", fraction=0.04)
    for leg in doc["legs"]:
        x, y, _ = leg["key_W_m"]
        a.annotate(str(leg["leg"]), (x, y), xytext=(6, 6), textcoords="offset points", fontsize=9,
                   color="k" if leg["success"] else "r", weight="bold")
    a.set_aspect("equal")
    a.autoscale_view()
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.legend(fontsize=7, loc="lower left")
    verdict = "completed" if doc["success"] else f"stopped at leg {doc['failed_leg']}"
    a.set_title(f"{doc['mission']} (seed {doc['seed']}): {verdict}, "
                f"{doc['legs_succeeded']}/{doc['legs_total']} legs, {doc['flight_s']:.1f} s")
    legs = doc["legs"]
    x = [leg["leg"] for leg in legs]
    y = [1e3 * (leg["offset_m"] if leg["offset_m"] is not None else np.nan) for leg in legs]
    colours = ["#1f77b4" if leg["kind"] == "grasp" else "#ff7f0e" for leg in legs]
    b.bar(x, y, color=colours)
    b.axhline(40, color="k", ls="--", lw=1, label="paper: grasp offsets < 40 mm")
    b.set_xlabel("leg (blue: grasp, offset at touch; orange: place, box from its target)")
    b.set_ylabel("offset [mm]")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def eval_picture(doc, out):
    reports = doc["reports"]
    legs = max(r["legs_total"] for r in reports)
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 5))
    success = np.zeros(legs)
    flown = np.zeros(legs)
    for r in reports:
        for leg in r["legs"]:
            k = leg["leg"] - 1
            flown[k] += 1
            success[k] += leg["success"]
            if leg["offset_m"] is not None and leg["success"]:
                jitter = np.random.default_rng(k + 17 * r["seed"]).uniform(-0.2, 0.2)
                a.plot(k + 1 + jitter, 1e3 * leg["offset_m"], ".",
                       color="#1f77b4" if leg["kind"] == "grasp" else "#ff7f0e", ms=4)
    a.axhline(40, color="k", ls="--", lw=1, label="paper: grasp offsets < 40 mm")
    a.set_xlabel("leg (blue: grasp, offset at touch; orange: place, box from its target)")
    a.set_ylabel("offset [mm]")
    a.legend(fontsize=8)
    a.set_title(f"{doc['mission']}: offsets of the succeeded legs over {doc['runs']} seeds")
    b.bar(np.arange(1, legs + 1), 100 * success / np.maximum(flown, 1), color="#2ca02c")
    for k in range(legs):
        b.annotate(f"{int(success[k])}/{int(flown[k])}", (k + 1, 1), ha="center", fontsize=7,
                   color="w")
    b.set_ylim(0, 105)
    b.set_xlabel("leg")
    b.set_ylabel("succeeded of those flown [%]")
    m = doc["missions_completed"]
    b.set_title(f"missions completed {m['count']}/{m['of']}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main():
    doc = json.load(open(sys.argv[1]))
    if doc.get("format") == "talon-mission":
        mission_picture(doc, sys.argv[2], sys.argv[3])
    elif doc.get("format") == "talon-eval-mission":
        eval_picture(doc, sys.argv[2])
    else:
        sys.exit(f"{sys.argv[1]}: not a talon mission or eval mission file")


if __name__ == "__main__":
    main()
