#!/usr/bin/python3
"""Plots `talon eval init` results: iteration and objective distributions per initializer.

Usage: plot_eval_init.py eval.json out.png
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
    methods = list(d["methods"].keys())
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    its = [np.array(d["methods"][m]["iterations"]) for m in methods]
    js = [np.array(d["methods"][m]["objectives"]) for m in methods]
    ax[0].boxplot(its, labels=methods, showfliers=False)
    ax[0].set_ylabel("optimizer iterations")
    ax[1].boxplot(js, labels=methods, showfliers=False)
    if d.get("pass_test") == "objective":  # tau_J bounds J itself: draw it on this axis
        ax[1].axhline(d["tau_J"], color="r", ls="--", label="tau_J")
        ax[1].legend()
    else:  # tau_J bounds the penalty part of J (or the file predates the field): not this axis
        ax[1].set_title("tau_J %.1f bounds the %s" % (
            d["tau_J"], "penalty part of J" if d.get("pass_test") == "penalties"
            else "quantity named by calibration.test"), fontsize=9)
    ax[1].set_ylabel("final objective J")
    for a, m in zip([ax[0]], [None]):
        a.grid(alpha=0.3)
    ax[1].grid(alpha=0.3)
    fig.suptitle("%d conditions (seed %d): pass rates %s" % (
        d["conditions"], d["seed"],
        ", ".join("%s %.1f %%" % (m, 100 * d["methods"][m]["pass_rate"]) for m in methods)))
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
