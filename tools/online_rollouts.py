"""Shared by the tracking tools: the passing Online plans of N conditions of seed 900, each flown
with simulator seed = scene index (run from the repository root, PYTHONPATH=build/python)."""
import talon


def passing_online_rollouts(n, seed=900):
    """Yields (plan, rollout) for each of the first n conditions whose Online plan passes."""
    planner = talon.Planner()
    conditions = planner.sample_conditions(seed, n)
    for k in range(n):
        plan = planner.plan(conditions[k])
        if plan.passed:
            yield plan, talon.simulate(plan, seed=k, planner=planner)
