"""Talon: whole-body grasping trajectories for an aerial manipulator.

    import talon
    planner = talon.Planner()                        # the repository's default files
    c = planner.sample_conditions(seed=7, count=1)[0]  # start/end relative to the grasp point
    plan = planner.plan(c, init="prior", deploy=True)  # prior -> optimizer -> critic
    rollout = talon.simulate(plan, seed=3)           # MuJoCo closed loop
    print(plan.J, plan.timings, rollout.complete, rollout.failure)

Arrays are numpy arrays (positions in metres, world frame, z up). Planning and simulation
release the GIL: a concurrent.futures.ThreadPoolExecutor plans and flies in parallel.
Bad input raises talon.InputError (a ValueError) naming the file or the field.
"""

import os as _os

# An installed module (PREFIX/lib/python3/dist-packages/talon) reads the configs and models
# installed beside it in PREFIX/share/talon, unless TALON_DATA_DIR says otherwise; from a build
# tree it reads the source tree's (talon::dataRoot in core/paths.h).
_installed = _os.path.normpath(_os.path.join(_os.path.dirname(__file__), *[_os.pardir] * 4,
                                             "share", "talon"))
if not _os.environ.get("TALON_DATA_DIR") and _os.path.isfile(
        _os.path.join(_installed, "config", "robot.yaml")):
    _os.environ["TALON_DATA_DIR"] = _installed

from ._talon import (  # noqa: F401, E402
    Critic,
    InputError,
    Planner,
    PlanResult,
    Prior,
    Rollout,
    __version__,
    data_dir,
    simulate,
    source_dir,
)

__all__ = ["Planner", "PlanResult", "Rollout", "Prior", "Critic", "InputError", "simulate"]
