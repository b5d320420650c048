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

from ._talon import (  # noqa: F401
    Critic,
    InputError,
    Planner,
    PlanResult,
    Prior,
    Rollout,
    __version__,
    simulate,
    source_dir,
)

__all__ = ["Planner", "PlanResult", "Rollout", "Prior", "Critic", "InputError", "simulate"]
