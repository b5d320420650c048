#!/usr/bin/python3
"""Headless check of a `talon view` HTML page.

Usage: check_viewer.py VIEW_HTML [--chromium /usr/bin/chromium] [--screenshot OUT.png]

1. Loads the page in headless Chromium (software WebGL through SwiftShader)
   with and without the mask hash, and reads the status the page writes to
   <body data-status>: it must be "ready" (first frame rendered); "error: ..."
   (window.onerror, unhandled rejection, console.error) or anything else fails.
2. Takes 800x600 screenshots of `#t=grasp&mask` and `#t=0&mask`. In mask mode
   the object is pure red and the gripper/end effector pure green, on white.
   At t_g the green centroid must lie near the red object (< --near px); at
   t = 0 the green and red centroids must be far apart (> --far px).
3. With --screenshot, also saves the normal view at t_g to OUT.png.

Run with Debian's /usr/bin/python3 (standard library + numpy + PIL only).
Exit 0 on pass, 1 on failure.
"""

import argparse
import html
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image

WIDTH, HEIGHT = 800, 600

# Flags that give headless Chromium (Debian package, run as root) a working
# software WebGL context.
CHROMIUM_FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-gpu-sandbox",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-extensions",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--mute-audio",
    "--force-device-scale-factor=1",
    "--enable-logging=stderr",
    "--v=0",
]


class CheckError(Exception):
    pass


class ChromiumHiccup(CheckError):
    """Chromium itself failed (no DOM, no screenshot, a timeout, rendering not finished in the
    virtual-time budget): retried, since a loaded shared machine makes that happen. A page error
    or console error is never retried."""


def retried(fn, *args, attempts=3):
    for k in range(attempts):
        try:
            return fn(*args)
        except ChromiumHiccup as e:
            if k == attempts - 1:
                raise
            print(f"  chromium hiccup, retrying ({k + 1}/{attempts - 1}): {e}")


def run_chromium(chromium, extra_args, url, timeout_s, budget_ms):
    """Runs one headless Chromium invocation; returns (stdout, stderr).

    Chromium runs in its own process group with a fresh profile directory; the
    whole group is killed afterwards, and on timeout.
    """
    profile = tempfile.mkdtemp(prefix="talon-viewer-chromium-")
    cmd = [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
           f"--virtual-time-budget={budget_ms}", *extra_args, url]
    proc = None
    try:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, start_new_session=True)
        try:
            out, err = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            kill_group(proc)
            proc.communicate()
            raise ChromiumHiccup(f"chromium timed out after {timeout_s} s on {url} "
                             f"(args: {' '.join(extra_args)})")
        return out.decode("utf-8", "replace"), err.decode("utf-8", "replace")
    except FileNotFoundError:
        raise CheckError(f"chromium not found at {chromium} (apt-get install -y chromium)")
    finally:
        if proc is not None:
            kill_group(proc)
        shutil.rmtree(profile, ignore_errors=True)


def kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


CONSOLE_RE = re.compile(r":CONSOLE(?:\(\d+\)|:\d+)\]\s*(.*)")


def console_errors(stderr):
    """Uncaught exceptions that Chromium logged from the page's console."""
    errors = []
    for line in stderr.splitlines():
        m = CONSOLE_RE.search(line)
        if m and ("Uncaught" in m.group(1) or "console.error" in m.group(1)):
            errors.append(m.group(1).strip())
    return errors


def check_status(chromium, url, timeout_s, budget_ms):
    out, err = run_chromium(chromium, ["--dump-dom"], url, timeout_s, budget_ms)
    m = re.search(r"<body\b[^>]*?\sdata-status=\"([^\"]*)\"", out)
    if not m:
        tail = "\n".join(err.strip().splitlines()[-5:])
        raise ChromiumHiccup(f"{url}: no <body data-status> in the dumped DOM "
                         f"(page did not load?)\nchromium stderr tail:\n{tail}")
    status = html.unescape(m.group(1))
    errors = console_errors(err)
    if status.startswith("error"):
        raise CheckError(f"{url}: page reported {status!r}")
    if errors:
        raise CheckError(f"{url}: console errors: " + " | ".join(errors[:5]))
    if status != "ready":
        raise ChromiumHiccup(f"{url}: page status is {status!r}, not 'ready' after "
                         f"{budget_ms} ms of virtual time (timeout)")
    print(f"  status ok  {url.split('#', 1)[-1] if '#' in url else '(no hash)'}: {status}")


def screenshot(chromium, url, path, timeout_s, budget_ms):
    if os.path.exists(path):
        os.remove(path)
    _, err = run_chromium(chromium, [f"--screenshot={path}", f"--window-size={WIDTH},{HEIGHT}"],
                          url, timeout_s, budget_ms)
    if not os.path.exists(path):
        tail = "\n".join(err.strip().splitlines()[-5:])
        raise ChromiumHiccup(f"{url}: chromium wrote no screenshot\nchromium stderr tail:\n{tail}")
    errors = console_errors(err)
    if errors:
        raise CheckError(f"{url}: console errors: " + " | ".join(errors[:5]))
    img = np.asarray(Image.open(path).convert("RGB")).astype(np.int32)
    if img.shape[:2] != (HEIGHT, WIDTH):
        raise CheckError(f"{url}: screenshot is {img.shape[1]}x{img.shape[0]}, not {WIDTH}x{HEIGHT}")
    return img


def masks(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    red = (r > 200) & (g < 60) & (b < 60)
    green = (g > 200) & (r < 60) & (b < 60)
    white = (r > 245) & (g > 245) & (b > 245)
    return red, green, white


def centroid(m):
    ys, xs = np.nonzero(m)
    return np.array([xs.mean(), ys.mean()])


def analyse(img, name):
    red, green, white = masks(img)
    nr, ng = int(red.sum()), int(green.sum())
    wf = float(white.mean())
    print(f"  {name}: red px {nr}, green px {ng}, white fraction {wf:.2f}")
    if wf < 0.2:
        raise CheckError(f"{name}: only {wf:.0%} of the image is white: mask mode not applied?")
    if nr == 0:
        raise CheckError(f"{name}: no red (object) pixels in the mask image")
    if ng == 0:
        raise CheckError(f"{name}: no green (gripper) pixels in the mask image")
    return red, green


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("view_html")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--screenshot", metavar="OUT.png",
                    help="also save the normal (non-mask) view at t_g here")
    ap.add_argument("--near", type=float, default=25.0,
                    help="max px from the green centroid to the nearest red pixel at t_g")
    ap.add_argument("--far", type=float, default=100.0,
                    help="min px between the green and red centroids at t = 0")
    ap.add_argument("--timeout", type=float, default=90.0, help="seconds per chromium run")
    ap.add_argument("--budget-ms", type=int, default=10000, help="virtual time budget per page load")
    ap.add_argument("--keep", metavar="DIR", help="keep the mask screenshots in DIR")
    args = ap.parse_args(argv)

    page = pathlib.Path(args.view_html)
    if not page.is_file():
        print(f"FAIL: {page} does not exist", file=sys.stderr)
        return 1
    base = page.resolve().as_uri()
    work = tempfile.mkdtemp(prefix="talon-viewer-check-")
    try:
        print(f"check_viewer: {page}")
        retried(check_status, args.chromium, base, args.timeout, args.budget_ms)
        for h in ("t=grasp&mask", "t=0&mask"):
            retried(check_status, args.chromium, f"{base}#{h}", args.timeout, args.budget_ms)

        grasp_img = retried(screenshot, args.chromium, f"{base}#t=grasp&mask",
                               os.path.join(work, "mask_grasp.png"), args.timeout, args.budget_ms)
        start_img = retried(screenshot, args.chromium, f"{base}#t=0&mask",
                               os.path.join(work, "mask_t0.png"), args.timeout, args.budget_ms)
        if args.keep:
            os.makedirs(args.keep, exist_ok=True)
            for f in ("mask_grasp.png", "mask_t0.png"):
                shutil.copy(os.path.join(work, f), os.path.join(args.keep, f))

        red_g, green_g = analyse(grasp_img, "t_g mask")
        gc = centroid(green_g)
        ys, xs = np.nonzero(red_g)
        near = float(np.min(np.hypot(xs - gc[0], ys - gc[1])))
        rc_g = centroid(red_g)
        print(f"  t_g: green centroid ({gc[0]:.1f}, {gc[1]:.1f}), red centroid "
              f"({rc_g[0]:.1f}, {rc_g[1]:.1f}); green centroid -> nearest red pixel "
              f"{near:.1f} px (limit < {args.near:g})")

        red_0, green_0 = analyse(start_img, "t=0 mask")
        gc0, rc0 = centroid(green_0), centroid(red_0)
        far = float(np.hypot(*(gc0 - rc0)))
        print(f"  t=0: green centroid ({gc0[0]:.1f}, {gc0[1]:.1f}), red centroid "
              f"({rc0[0]:.1f}, {rc0[1]:.1f}); distance {far:.1f} px (limit > {args.far:g})")

        if not near < args.near:
            raise CheckError(f"at t_g the gripper is {near:.1f} px from the object (limit {args.near:g})")
        if not far > args.far:
            raise CheckError(f"at t=0 the gripper is only {far:.1f} px from the object "
                             f"(limit {args.far:g}): the check could not tell apart grasp and start")

        if args.screenshot:
            retried(check_status, args.chromium, f"{base}#t=grasp", args.timeout, args.budget_ms)
            tmp = os.path.join(work, "normal_grasp.png")
            retried(screenshot, args.chromium, f"{base}#t=grasp", tmp, args.timeout, args.budget_ms)
            out_dir = os.path.dirname(os.path.abspath(args.screenshot))
            os.makedirs(out_dir, exist_ok=True)
            shutil.copy(tmp, args.screenshot)
            print(f"  saved normal view at t_g to {args.screenshot}")
    except CheckError as e:
        print(f"FAIL: {e}", file=sys.stderr)
        return 1
    except subprocess.SubprocessError as e:
        print(f"FAIL: running chromium: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("PASS: viewer renders; gripper at the object at t_g and away from it at t=0")
    return 0


if __name__ == "__main__":
    sys.exit(main())
