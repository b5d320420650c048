#!/usr/bin/python3
"""Turns the PPM frames of `talon simulate --frames DIR` into PNGs and a contact sheet
(DIR/rollout.png) of the approach (t_g - 0.5 s), the touch (t_g) and the lift (t_g + 0.5 s).
Each raw .ppm is removed once its .png is written (--keep-ppm keeps them). With --grid (the
frames of `talon mission --frames DIR`) the sheet is DIR/flight.png: eight frames evenly spread
over the flight.

Usage: frames_to_png.py DIR [--keep-ppm] [--grid]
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
    grid = "--grid" in args
    args = [a for a in args if a not in ("--keep-ppm", "--grid")]
    if len(args) != 1:
        sys.exit("usage: frames_to_png.py DIR [--keep-ppm] [--grid]")
    folder = args[0]
    frames = sorted(glob.glob(os.path.join(folder, "frame_*.ppm")), key=lambda p: int(os.path.basename(p)[6:-4]))
    if not frames:
        sys.exit("no frames in " + folder)
    pngs = []
    for f in frames:
        Image.open(f).save(f[:-4] + ".png")
        pngs.append(f[:-4] + ".png")
    times = [int(os.path.basename(p)[6:-4]) for p in frames]
    if grid:
        # Eight frames evenly spread over the flight.
        chosen = [round(i * (len(frames) - 1) / 7) for i in range(8)] if len(frames) > 1 else [0]
        picks = [(pngs[i], "t = %.1f s" % (times[i] / 1000.0)) for i in chosen]
        sheet(picks, (2, 4), (16, 6.4), os.path.join(folder, "flight.png"), 90)
    else:
        # The frame window is t_g - 1 s .. t_g + 1 s: pick 0.5 s, 1.0 s and 1.5 s into it.
        picks = []
        for offset, label in [(500, "approach"), (1000, "touch (t_g)"), (1500, "lift")]:
            best = min(range(len(times)), key=lambda i: abs(times[i] - (times[0] + offset)))
            picks.append((pngs[best], "%s, t = %.2f s" % (label, times[best] / 1000.0)))
        sheet(picks, (1, 3), (15, 4.2), os.path.join(folder, "rollout.png"), 100)
    if not keep:
        for f in frames:
            os.remove(f)


def sheet(picks, shape, size, path, dpi):
    """The (png, title) picks in a grid of @p shape, written to @p path."""
    fig, ax = plt.subplots(*shape, figsize=size)
    for a, (f, title) in zip(ax.flat, picks):
        a.imshow(Image.open(f))
        a.set_title(title)
    for a in ax.flat:
        a.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)

if __name__ == "__main__":
    main()
