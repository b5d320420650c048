#!/usr/bin/python3
"""Plots `talon train critic` quality: a reliability diagram per head on the test split
(mean predicted probability vs observed frequency, bin counts as bar widths' labels) and the
members' training curves.

Usage: plot_critic_quality.py quality.json out.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(x):
    """A number for the title, "n/a" where the report has none (one class absent)."""
    return "n/a" if x is None else f"{x:.3f}"


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    heads = d["test"]["heads"]
    fig, ax = plt.subplots(1, 4, figsize=(17, 4))
    # The task's three events, in the report's order (grasp: contact, lift, complete).
    for a, name in zip(ax[:3], list(heads)[:3]):
        h = heads[name]
        bins = [b for b in h["reliability"] if b["count"] > 0]
        a.plot([0, 1], [0, 1], "k--", lw=1, label="perfect calibration")
        a.plot([b["predicted"] for b in bins], [b["observed"] for b in bins], "o-",
               label="critic (ensemble mean)")
        for b in bins:
            a.annotate(str(b["count"]), (b["predicted"], b["observed"]), fontsize=7,
                       textcoords="offset points", xytext=(3, -9))
        a.set_xlim(0, 1)
        a.set_ylim(0, 1)
        a.set_xlabel("predicted probability")
        a.set_ylabel("observed frequency")
        a.set_title(f"{name}: AUC {num(h['auc'])}, ECE {num(h['ece'])}")
        a.grid(alpha=0.3)
        a.legend(loc="upper left", fontsize=8)
    for k, m in enumerate(d["members"]):
        ax[3].plot(m["train"], color=f"C{k}", ls="-", label=f"member {k} train")
        ax[3].plot(m["validation"], color=f"C{k}", ls="--", label=f"member {k} validation")
    ax[3].set_xlabel("epoch")
    ax[3].set_ylabel("L_EAC")
    ax[3].set_title("training curves")
    ax[3].grid(alpha=0.3)
    ax[3].legend(fontsize=7)
    fig.suptitle(f"Critic on {d['test']['rows']} held-out candidates "
                 f"(same-scene ranking accuracy {num(d['test']['pair_ranking_accuracy'])})")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
