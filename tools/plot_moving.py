#!/usr/bin/python3
"""Pictures of the moving-object evaluation (issue 25).

  plot_moving.py eval.json out.png
      talon eval moving: success against the object's speed for one plan at the start (open
      loop) and receding-horizon replanning, without and with the mid-approach change (95 %
      Wilson intervals); beside it the replanning latency's distribution with its p50 and p99.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    with open(argv[1]) as f:
        doc = json.load(f)
    fig, (ax, lat) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    styles = {("open_loop", False): ("#888888", "o", "open loop"),
              ("open_loop", True): ("#888888", "s", "open loop, with change"),
              ("replanned", False): ("#1f77b4", "o", "replanned"),
              ("replanned", True): ("#d62728", "s", "replanned, with change")}
    for (method, change), (colour, marker, label) in styles.items():
        cells = [c for c in doc["cells"] if c["method"] == method and c["change"] == change]
        v = np.array([c["speed_m_s"] for c in cells])
        r = np.array([100 * c["success"]["rate"] for c in cells])
        lo = np.array([100 * c["success"]["ci95"][0] for c in cells])
        hi = np.array([100 * c["success"]["ci95"][1] for c in cells])
        ls = "--" if change else "-"
        ax.errorbar(v, r, yerr=[r - lo, hi - r], color=colour, marker=marker, ls=ls, capsize=3,
                    label=label)
    ax.set_xlabel("object speed [m/s]")
    ax.set_ylabel("grasps completed [%]")
    ax.set_ylim(0, 102)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"{doc['conditions']} conditions per point (seed {doc['seed']})")
    rep = doc["replanning"]
    lat.set_title("replanning latency")
    if rep["latency_ms"] is not None:
        lat.axvline(rep["latency_ms"]["p50"], color="#1f77b4", label=f"p50 {rep['latency_ms']['p50']:.2f} ms")
        lat.axvline(rep["latency_ms"]["p99"], color="#d62728", label=f"p99 {rep['latency_ms']['p99']:.2f} ms")
        lat.axvline(1e3 * rep["deadline_s"], color="k", ls=":", label="deadline")
        edges, counts = rep["histogram_ms"]["edges"], rep["histogram_ms"]["counts"]
        lat.bar(edges[:-1], counts, width=np.diff(edges), align="edge", color="#9ecae1")
        lat.set_yscale("log")
        lat.legend(fontsize=8, loc="center right")
        lat.set_xlabel("wall time per replan [ms]")
        lat.text(0.02, 0.95, f"{rep['replans']} replans, {rep['late']} late, {rep['failed']} failed",
                 transform=lat.transAxes, va="top", fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)


if __name__ == "__main__":
    main(sys.argv)
