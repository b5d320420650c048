#!/usr/bin/python3
"""Plots a rollout log (talon simulate --log): platform and end-effector tracking error, gripper
closure and finger contacts, object height, tilt and thrust over time.

Usage: plot_rollout.py log.csv out.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    t = d["t"]
    ep = np.sqrt((d["p_x"] - d["p_ref_x"]) ** 2 + (d["p_y"] - d["p_ref_y"]) ** 2 + (d["p_z"] - d["p_ref_z"]) ** 2)
    ee = np.sqrt((d["ee_x"] - d["ee_ref_x"]) ** 2 + (d["ee_y"] - d["ee_ref_y"]) ** 2 + (d["ee_z"] - d["ee_ref_z"]) ** 2)
    fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(t, 1e3 * ep, label="platform")
    ax[0].plot(t, 1e3 * ee, label="end effector")
    ax[0].set_ylabel("tracking error [mm]")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, 1e3 * d["gripper_m"], color="#e67e22", label="finger closure")
    ax[1].set_ylabel("closure [mm]")
    ax1 = ax[1].twinx()
    ax1.step(t, d["finger_contacts"], color="k", lw=1, where="post", label="fingers on object")
    ax1.set_ylabel("fingers on object")
    ax1.set_ylim(-0.1, 2.2)
    ax[2].plot(t, d["object_z"], color="#c0392b", label="object z")
    ax[2].plot(t, d["ee_z"], color="#f1c40f", label="end effector z")
    ax[2].set_ylabel("height [m]")
    ax[2].legend(fontsize=8)
    ax[3].plot(t, d["tilt_deg"], label="tilt [deg]")
    ax[3].plot(t, d["thrust_n"], label="thrust [N]")
    ax[3].legend(fontsize=8)
    ax[3].set_xlabel("trajectory time [s] (negative: settle)")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
