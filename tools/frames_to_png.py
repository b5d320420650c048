#!/usr/bin/python3
"""Turns the PPM frames of `talon simulate --frames DIR` into PNGs and a contact sheet
(DIR/rollout.png) of the approach (t_g - 0.5 s), the touch (t_g) and the lift (t_g + 0.5 s).
Each raw .ppm is removed once its .png is written (--keep-ppm keeps them).

Usage: frames_to_png.py DIR [--keep-ppm]
"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402


def main():
    args = sys.argv[1:]
    keep = "--keep-ppm" in args
    args = [a for a in args if a != "--keep-ppm"]
    if len(args) != 1:
        sys.exit("usage: frames_to_png.py DIR [--keep-ppm]")
    folder = args[0]
    frames = sorted(glob.glob(os.path.join(folder, "frame_*.ppm")), key=lambda p: int(os.path.basename(p)[6:-4]))
    if not frames:
        sys.exit("no frames in " + folder)
    pngs = []
    for f in frames:
        Image.open(f).save(f[:-4] + ".png")
        pngs.append(f[:-4] + ".png")
    # The frame window is t_g - 1 s .. t_g + 1 s: pick 0.5 s, 1.0 s and 1.5 s into it.
    times = [int(os.path.basename(p)[6:-4]) for p in frames]
    start = times[0]
    picks = []
    for offset, label in [(500, "approach"), (1000, "touch (t_g)"), (1500, "lift")]:
        best = min(range(len(times)), key=lambda i: abs(times[i] - (start + offset)))
        picks.append((pngs[best], label, times[best]))
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    for a, (f, label, ms) in zip(ax, picks):
        a.imshow(Image.open(f))
        a.set_title("%s, t = %.2f s" % (label, ms / 1000.0))
        a.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "rollout.png"), dpi=100)
    if not keep:
        for f in frames:
            os.remove(f)


if __name__ == "__main__":
    main()
