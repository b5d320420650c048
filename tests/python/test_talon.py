"""Tests of the Python module `talon` (run by ctest as python_pytest, PYTHONPATH=build/python)."""

import concurrent.futures
import json
import math
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import talon

# The README's default condition: start 1.5 m before the grasp point, end 1.5 m past it.
DEFAULT_C = np.array([-1.5, 0.2, 0.5, 1.5, -0.3, 0.4])
REPO = talon.source_dir


@pytest.fixture(scope="module")
def planner():
    return talon.Planner()


@pytest.fixture(scope="module")
def heuristic_plan(planner):
    return planner.plan(DEFAULT_C, init="heuristic")


def test_heuristic_plan_arrays_and_endpoints(planner, heuristic_plan):
    r = heuristic_plan
    assert r.planned and r.passed and r.usable, r
    assert r.status in ("converged", "iteration_limit")
    assert r.iterations <= 60  # tau_iter
    assert r.method == "heuristic"
    assert r.z.shape == (planner.z_size,) and r.z0.shape == (planner.z_size,)
    n = r.t.shape[0]
    assert n == int(math.floor(r.duration * 100 + 1e-9)) + 1
    assert r.platform.shape == (n, 3) and r.ee.shape == (n, 3) and r.ee_D.shape == (n, 3)
    # The platform starts and ends at the condition's positions (local frame + grasp point).
    # The last sample is at floor(100 T) / 100, up to 10 ms before the end, where the platform
    # comes to rest (v = a = 0 at T): there it is within jerk * dt^3 / 6, well below 1e-5 m.
    g = planner.grasp_point
    np.testing.assert_allclose(r.platform[0], g + DEFAULT_C[:3], atol=1e-9)
    np.testing.assert_allclose(r.platform[-1], g + DEFAULT_C[3:], atol=1e-5)
    np.testing.assert_allclose(r.condition, DEFAULT_C, atol=1e-12)
    # At t_g the end effector is at the grasp point (the grasp position error it reports).
    k = int(round(r.grasp_time * 100))
    ee_tg = r.ee[k] + (r.grasp_time - r.t[k]) * np.gradient(r.ee, r.t, axis=0)[k]
    assert np.linalg.norm(ee_tg - g) < r.grasp_errors["position_m"] + 5e-3
    assert r.grasp_errors["position_m"] < 0.01
    # J is the sum of its terms.
    assert abs(sum(r.terms.values()) - r.J) < 1e-6 * max(1.0, abs(r.J))
    assert r.J > 0 and r.iterations > 0
    assert set(r.timings) >= {"init_ms", "solve_ms", "inspect_ms"}


def test_plan_matches_cli_trajectory_file(planner, heuristic_plan, tmp_path):
    """The module writes the same file as talon plan: same z and samples for the same input."""
    out = tmp_path / "py.json"
    heuristic_plan.save(str(out))
    cli = tmp_path / "cli.json"
    subprocess.run([os.environ.get("TALON_BIN", os.path.join(REPO, "build", "bin", "talon")), "plan", "--condition",
                    ",".join(str(v) for v in DEFAULT_C), "--init", "heuristic", "--out", str(cli)],
                   check=True, capture_output=True)
    a, b = json.loads(out.read_text()), json.loads(cli.read_text())
    assert a["format"] == "talon-trajectory"
    np.testing.assert_allclose(a["z"], b["z"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a["samples"]["p_b"], b["samples"]["p_b"], atol=1e-12)
    np.testing.assert_allclose(a["samples"]["p_b"], heuristic_plan.platform, atol=1e-12)


def test_reoptimizing_from_the_optimum_stays_there(planner):
    best = planner.plan(DEFAULT_C, init="prior")
    assert best.status == "converged", best
    r = planner.plan(DEFAULT_C, init=best.z)
    assert r.method == "given" and r.passed
    np.testing.assert_allclose(r.z0, best.z, atol=0)
    assert r.J <= best.J + 1e-6 * best.J
    assert r.iterations < best.iterations


def test_prior_predict_is_the_plan_initialization(planner):
    prior = talon.Prior()
    r = planner.plan(DEFAULT_C, init="prior")
    np.testing.assert_allclose(prior.predict(DEFAULT_C), r.z0, atol=1e-12)
    batch = prior.predict(np.stack([DEFAULT_C, DEFAULT_C * 0.9]))
    assert batch.shape == (2, planner.z_size)
    np.testing.assert_allclose(batch[0], r.z0, atol=1e-12)
    assert "data_hash" in prior.metadata


def test_deployed_plan_reports_its_calls(planner):
    r = planner.plan(DEFAULT_C, deploy=True)
    d = r.deployment
    assert r.accepted is True and r.passed
    assert 1 <= d["calls"] <= 4
    assert len(d["attempts"]) == d["calls"]
    assert r.timings["deploy_total_ms"] > 0
    # The accepted trajectory's critic score, recomputed by talon.Critic, is the report's.
    critic = talon.Critic()
    s = critic.score(r)
    accepted = [a for a in d["attempts"] if a["accepted"]][0]
    assert abs(s["score"] - accepted["score"]) < 1e-9
    assert s["score"] >= critic.tau
    assert planner.plan(DEFAULT_C, init="heuristic").accepted is None


def test_simulate_result_and_file_agree(planner, heuristic_plan, tmp_path):
    path = tmp_path / "t.json"
    heuristic_plan.save(str(path))
    a = talon.simulate(heuristic_plan, seed=3)
    b = talon.simulate(str(path), seed=3, planner=planner)
    assert a.complete and a.contact and a.lift and a.failure == "none", a.detail
    assert a.outcome["metrics"] == b.outcome["metrics"]
    np.testing.assert_array_equal(a.p, b.p)
    n = a.t.shape[0]
    assert a.p.shape == (n, 3) and a.object.shape == (n, 3) and a.gripper.shape == (n,)
    assert np.all(np.diff(a.t) > 0)
    # The object ends lifted, held by both fingers.
    assert a.object[-1, 2] > a.object[0, 2] + 0.02
    assert a.finger_contacts[-1] == 2
    log = tmp_path / "log.csv"
    a.save_log(str(log))
    assert log.read_text().splitlines()[0].startswith("t,p_ref_x")


def test_critic_gradients_match_finite_differences(planner, heuristic_plan):
    critic = talon.Critic()
    base = critic.score(heuristic_plan, gradient=True)
    g = base["score_gradient_z"]
    rng = np.random.default_rng(5)
    d = rng.standard_normal(g.shape[0])
    d /= np.linalg.norm(d)
    eps = 1e-5
    sp = critic.score(planner=planner, condition=DEFAULT_C, z=heuristic_plan.z + eps * d)["score"]
    sm = critic.score(planner=planner, condition=DEFAULT_C, z=heuristic_plan.z - eps * d)["score"]
    fd = (sp - sm) / (2 * eps)
    assert abs(fd - g @ d) < 1e-4 * max(1.0, abs(fd)), (fd, g @ d)
    psi = base["features"]
    f = critic.score_features(psi, gradient=True)
    assert abs(f["score"] - base["score"]) < 1e-12
    e = rng.standard_normal(psi.shape[0])
    fp = critic.score_features(psi + eps * e)["score"]
    fm = critic.score_features(psi - eps * e)["score"]
    assert abs((fp - fm) / (2 * eps) - f["score_gradient"] @ e) < 1e-5 * max(1.0, abs(fp))


def test_bad_input_raises_input_error(planner, heuristic_plan, tmp_path):
    with pytest.raises(talon.InputError, match="condition"):
        planner.plan(np.array([np.nan, 0, 0.5, 1.5, 0, 0.4]), init="heuristic")
    with pytest.raises(talon.InputError, match="condition"):
        planner.plan(np.array([1e9, 0, 0.5, 1.5, 0, 0.4]), init="heuristic")
    with pytest.raises(talon.InputError, match="entries"):
        planner.plan(DEFAULT_C, init=np.zeros(3))
    with pytest.raises(talon.InputError, match="non-finite"):
        planner.plan(DEFAULT_C, init=np.full(planner.z_size, np.inf))
    with pytest.raises(talon.InputError):
        planner.plan(DEFAULT_C, init=str(tmp_path / "missing.json"))
    with pytest.raises(talon.InputError, match="grasp"):
        planner.plan(DEFAULT_C, init="heuristic", grasp_cost="nonsense")
    with pytest.raises(talon.InputError, match="prior"):
        planner.plan(DEFAULT_C, init="heuristic", deploy=True)
    with pytest.raises(talon.InputError):
        talon.Planner(scene=str(tmp_path / "no-such-scene.yaml"))
    with pytest.raises(talon.InputError):
        talon.Prior(str(tmp_path / "missing.safetensors"))
    with pytest.raises(talon.InputError, match="6 numbers"):
        planner.plan(np.zeros(5), init="heuristic")
    # A truncated and a bit-flipped trajectory file are refused, never flown.
    good = tmp_path / "good.json"
    heuristic_plan.save(str(good))
    text = good.read_bytes()
    (tmp_path / "cut.json").write_bytes(text[: len(text) // 2])
    with pytest.raises(talon.InputError):
        talon.simulate(str(tmp_path / "cut.json"), planner=planner)
    flipped = text.replace(b'"z": [\n  -0.', b'"z": [\n  -1.', 1)
    assert flipped != text
    (tmp_path / "flip.json").write_bytes(flipped)
    with pytest.raises(talon.InputError):
        talon.simulate(str(tmp_path / "flip.json"), planner=planner)
    with pytest.raises(talon.InputError):
        heuristic_plan.save("")


def test_sampled_conditions_are_deterministic_and_plannable(planner):
    a = planner.sample_conditions(seed=11, count=5)
    b = planner.sample_conditions(seed=11, count=5)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (5, 6)
    np.testing.assert_array_equal(planner.sample_conditions(seed=11, count=2, first=3), a[3:])
    assert all(planner.condition_problem(c) == "" for c in a)
    assert not np.array_equal(a, planner.sample_conditions(seed=12, count=5))
    g = planner.grasp_point
    np.testing.assert_allclose(planner.condition(g + DEFAULT_C[:3], g + DEFAULT_C[3:]), DEFAULT_C,
                               atol=1e-12)


def test_thread_pool_plans_as_serial(planner):
    conditions = planner.sample_conditions(seed=21, count=6)
    serial = [planner.plan(c, init="prior").z for c in conditions]
    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        parallel = list(pool.map(lambda c: planner.plan(c, init="prior").z, conditions))
    for s, p in zip(serial, parallel):
        np.testing.assert_array_equal(s, p)


def test_simulation_releases_the_gil(heuristic_plan):
    """The main thread keeps running Python while another thread is inside the simulator.

    With the GIL held for five rollouts (~0.15 s or more), the main thread could not take a
    single step strictly inside a call; released, it takes many 1 ms steps there.
    """
    window = {}

    def worker():
        window["start"] = time.monotonic()
        for seed in range(5):  # ~0.15 s of simulation or more
            talon.simulate(heuristic_plan, seed=seed, log=False)
        window["end"] = time.monotonic()

    steps = []
    t = threading.Thread(target=worker)
    t.start()
    while t.is_alive():
        steps.append(time.monotonic())
        time.sleep(0.001)
    t.join()
    start, end = window["start"] + 0.02, window["end"] - 0.02
    assert end - start > 0.05, "the rollout was too short to tell"
    inside = sum(1 for s in steps if start < s < end)
    assert inside >= 10, (inside, end - start)


def test_example_script_runs(tmp_path):
    out = tmp_path / "example"
    env = dict(os.environ)
    r = subprocess.run([sys.executable, os.path.join(REPO, "examples", "plan_and_fly.py"),
                        "--out", str(out)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (out / "plan_and_fly.png").stat().st_size > 10000
    assert (out / "trajectory.json").exists()
    assert "complete" in r.stdout


def test_hostile_inputs_found_by_the_probe(planner, heuristic_plan, tmp_path):
    # An initial guess the optimizer cannot use is refused before any sampling (it grew memory
    # without bound: 1e5 s pieces sampled at 100 Hz).
    z = heuristic_plan.z.copy()
    z[-planner.pieces:] = 1e5
    with pytest.raises(talon.InputError, match="cannot be optimized"):
        planner.plan(DEFAULT_C, init=z)
    saved = tmp_path / "long.json"
    heuristic_plan.save(str(saved))
    doc = json.loads(saved.read_text())
    doc["z"][-1] = 1e5
    saved.write_text(json.dumps(doc))
    with pytest.raises(talon.InputError):
        planner.plan(DEFAULT_C, init=str(saved))
    # A damaged file's message survives its bytes and names the file.
    garbage = tmp_path / "g.yaml"
    garbage.write_bytes(bytes(range(256)) * 8)
    with pytest.raises(talon.InputError) as e:
        talon.Planner(robot=str(garbage))
    assert "g.yaml" in str(e.value)
    # A file of comments only is no robot.
    comments = tmp_path / "c.yaml"
    comments.write_text("# nothing here\n")
    with pytest.raises(talon.InputError, match="no settings"):
        talon.Planner(robot=str(comments))
    # A result belongs to its planner; a file to its scene.
    other = talon.Planner(scene=os.path.join(REPO, "config", "scenes", "clutter.yaml"))
    with pytest.raises(talon.InputError, match="another Planner"):
        talon.simulate(heuristic_plan, planner=other)
    with pytest.raises(talon.InputError, match="another scene"):
        talon.simulate(_saved(heuristic_plan, tmp_path), planner=other)
    # Absurd features, z and conditions are refused, never scored or predicted.
    critic = talon.Critic()
    with pytest.raises(talon.InputError):
        critic.score_features(np.full(critic.feature_size, 1e154))
    with pytest.raises(talon.InputError):
        critic.score(planner=planner, condition=DEFAULT_C, z=np.full(planner.z_size, 1e200))
    with pytest.raises(talon.InputError):
        talon.Prior().predict(np.full(6, 1e100))
    assert talon.Prior().predict(np.zeros((0, 6))).shape == (0, planner.z_size)
    with pytest.raises(TypeError):
        planner.plan(DEFAULT_C, init=None)
    with pytest.raises(talon.InputError):
        planner.sample_conditions(seed=1, count=3, first=2**64 - 2)


def _saved(plan, tmp_path):
    path = tmp_path / "planned.json"
    plan.save(str(path))
    return str(path)


def test_an_output_never_replaces_an_input(tmp_path):
    # Issue 22 item 4: PlanResult.save('robot.yaml') replaced the Planner's own robot file.
    robot = tmp_path / "robot.yaml"
    robot.write_text(open(os.path.join(REPO, "config", "robot.yaml")).read())
    before = robot.read_bytes()
    own = talon.Planner(robot=str(robot))
    plan = own.plan(DEFAULT_C)
    with pytest.raises(talon.InputError, match="never replaces an input"):
        plan.save(str(robot))
    link = tmp_path / "hard.yaml"
    os.link(robot, link)
    with pytest.raises(talon.InputError, match="never replaces an input"):
        plan.save(str(link))
    assert robot.read_bytes() == before
    # A log may not replace the trajectory it flew.
    path = tmp_path / "t.json"
    plan.save(str(path))
    rollout = talon.simulate(str(path), seed=1, planner=own)
    with pytest.raises(talon.InputError, match="never replaces an input"):
        rollout.save_log(str(path))
    assert json.loads(path.read_text())["z"]


def test_python_values_are_taken_as_they_are(planner):
    # Issue 22 item 12: a complex z0 was silently made real, a NaN start gave a NaN condition,
    # count=True was taken as 1.
    z = planner.plan(DEFAULT_C).z
    with pytest.raises(talon.InputError, match="complex"):
        planner.plan(DEFAULT_C, init=z.astype(complex))
    # Booleans are not numbers (the second probe: they were taken as 0 / 1).
    with pytest.raises(talon.InputError, match="booleans"):
        planner.plan([True] * 6)
    with pytest.raises(talon.InputError, match="booleans"):
        planner.plan(DEFAULT_C, init=z.astype(bool))
    # Stop 31: numpy's scalars in a list (np.bool_ is no Python bool), and complex in a list.
    with pytest.raises(talon.InputError, match="booleans"):
        planner.plan([np.bool_(True)] + list(DEFAULT_C[1:]))
    with pytest.raises(talon.InputError, match="booleans"):
        planner.plan(tuple(np.array(DEFAULT_C) > 0))
    with pytest.raises(talon.InputError, match="complex"):
        planner.plan([complex(DEFAULT_C[0], 1.0)] + list(DEFAULT_C[1:]))
    assert planner.plan([np.float64(v) for v in DEFAULT_C]).z.shape == z.shape
    with pytest.raises(talon.InputError, match="finite"):
        planner.condition([float("nan")] * 3, [1.0, 0.0, 1.0])
    with pytest.raises(talon.InputError, match="integer"):
        planner.sample_conditions(seed=1, count=True)
    assert planner.sample_conditions(seed=1, count=2).shape == (2, 6)


def test_save_log_never_replaces_a_file_of_its_planner(tmp_path):
    # The probe's D5: Rollout.save_log replaced the planner's own simulator file.
    sim = tmp_path / "sim.yaml"
    sim.write_text(open(os.path.join(talon.data_dir, "config", "sim.yaml")).read())
    before = sim.read_text()
    q = talon.Planner(sim=str(sim))
    rollout = talon.simulate(q.plan(DEFAULT_C, init="heuristic"), seed=1)
    with pytest.raises(talon.InputError, match="never replaces an input"):
        rollout.save_log(str(sim))
    assert sim.read_text() == before
    rollout.save_log(str(tmp_path / "log.csv"))
    assert (tmp_path / "log.csv").read_text().startswith("t,")


def test_optimize_false_gives_the_initialization_as_it_is(planner):
    # Issue 22, first use: an edited z0 can be flown as given.
    z = planner.plan(DEFAULT_C).z.copy()
    z[0] += 0.05
    p = planner.plan(DEFAULT_C, init=z, optimize=False)
    assert p.status == "not_optimized"
    assert p.iterations == 0
    np.testing.assert_array_equal(p.z, z)
    assert talon.simulate(p, seed=1).failure != "not_flown"
    assert planner.plan(DEFAULT_C, init=z).status != "not_optimized"
    with pytest.raises(talon.InputError, match="optimize"):
        planner.plan(DEFAULT_C, deploy=True, optimize=False)


def test_wrong_values_are_input_errors_and_signatures_name_python_types(planner, tmp_path):
    # Issue 22, first use: a wrong value of the right kind raised pybind11's "TypeError:
    # incompatible function arguments"; help() named a C++ type.
    with pytest.raises(talon.InputError, match="condition: give 6 numbers"):
        planner.plan([1, 2, 3])
    with pytest.raises(talon.InputError, match="start_W: give 3 numbers"):
        planner.condition([1.0, 2.0], [1.0, 0.0, 1.0])
    path = tmp_path / "t.json"
    planner.plan(DEFAULT_C, init="heuristic").save(str(path))
    with pytest.raises(talon.InputError, match="seed: -1 is not an integer"):
        talon.simulate(str(path), seed=-1)
    with pytest.raises(talon.InputError, match="seed"):
        talon.simulate(str(path), seed=2**64)
    with pytest.raises(talon.InputError, match="seed"):
        planner.sample_conditions(seed=-3, count=1)
    # Another kind of value is Python's TypeError, naming the argument.
    with pytest.raises(TypeError, match="seed: expected an integer"):
        talon.simulate(str(path), seed="3")
    with pytest.raises(TypeError, match="condition: expected real numbers"):
        planner.plan(None)
    for doc in (talon.Planner.plan.__doc__, talon.simulate.__doc__):
        assert "talon::" not in doc, doc
    assert "-> talon._talon.PlanResult" in talon.Planner.plan.__doc__
    assert "-> talon._talon.Rollout" in talon.simulate.__doc__


def test_the_gate_task_plans_eight_number_conditions():
    # Issue 23: Planner(task="gate") takes the gate's files; its conditions carry the gate's roll
    # and pitch after the start and end, and a 6-number condition is refused.
    gate = talon.Planner(task="gate")
    cs = gate.sample_conditions(5, 3)
    assert cs.shape == (3, 8)
    r = gate.plan(cs[0], init="heuristic")
    assert r.planned and r.passed
    assert r.terms["gate_clearance"] >= 0.0
    with pytest.raises(talon.InputError, match="8 numbers"):
        gate.plan(cs[0][:6], init="heuristic")
    with pytest.raises(talon.InputError, match="task"):
        talon.Planner(task="juggle")


def test_a_mission_is_planned_and_flown_leg_by_leg():
    # Cycle Grasp on seed 0: twelve legs in one flight, every grasp within the paper's 4 cm.
    doc = talon.mission("cycle-grasp", seed=0)
    assert doc["format"] == "talon-mission"
    assert doc["legs_total"] == 12
    assert doc["success"], [leg["detail"] for leg in doc["legs"] if not leg["success"]]
    grasps = [leg for leg in doc["legs"] if leg["kind"] == "grasp"]
    assert len(grasps) == 6 and all(0.0 <= leg["offset_m"] < 0.04 for leg in grasps)
    assert all(leg["calls"] >= 1 and leg["planning_ms"] > 0.0 for leg in doc["legs"])
    assert doc["flight_s"] > 0.0
    with pytest.raises(talon.InputError):
        talon.mission(os.path.join(REPO, "config", "missions", "absent.yaml"))


def test_a_moving_box_is_grasped_with_replanning():
    # Issue 25: a box at 0.3 m/s that changes once; replanned at 50 Hz the grasp completes and
    # every replan switched in continuously (no jump); open loop is one plan.
    doc = talon.moving(condition=0, speed=0.3, seed=0, change=True)
    assert doc["format"] == "talon-moving" and doc["method"] == "replanned"
    assert doc["outcome"]["complete"], doc["outcome"]
    switched = [p for p in doc["plans"] if p["result"] == "switched"]
    assert len(switched) > 20
    assert all(p["jump"]["p_m"] < 1e-9 and p["jump"]["a_m_s2"] < 1e-8 for p in switched)
    once = talon.moving(condition=0, speed=0.3, seed=0, change=True, replan=False)
    assert len(once["plans"]) == 1 and once["method"] == "open_loop"
    with pytest.raises(talon.InputError):
        talon.moving(speed=-1.0)
