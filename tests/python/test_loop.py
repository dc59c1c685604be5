"""sca.Loop: the C++ closed step from Python; the Fig. 6 trajectory against `sca run`."""
import csv

import numpy as np
import pytest

import sca
from conftest import ASIMO, run_cli

FIG6_TARGET = np.array([0.38, -0.25, 1.20])  # models/asimo/fig6.yaml, l_hand at t = 0


def test_fig6_trajectory_equals_cpp_run(asimo, tmp_path):
    """600 steps of Loop.step with fig6.yaml's target and config (the defaults)
    give the q columns of `sca run models/asimo/fig6.yaml` to full precision."""
    out = tmp_path / "fig6"
    run_cli("run", ASIMO / "fig6.yaml", "--out", out)
    with open(out / "trace.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 600
    expected = np.array([[float(r["q_" + j]) for j in asimo.joint_names] for r in rows[:600]])
    expected_d = np.array([float(r["min_distance"]) for r in rows[:600]])

    loop = sca.Loop(asimo, controller="nullspace-task-interval", backend="ssl", dt=0.005)
    loop.reset(asimo.rest_posture)
    loop.set_target("l_hand", FIG6_TARGET)
    q = np.empty((600, asimo.nq))
    d = np.empty(600)
    for k in range(600):
        q[k] = loop.q
        loop.step()
        d[k] = loop.report["min_distance"]
    np.testing.assert_array_equal(q, expected)
    np.testing.assert_array_equal(d, expected_d)


def test_tick_equals_step(asimo):
    a = sca.Loop(asimo)
    b = sca.Loop(asimo)
    for lp in (a, b):
        lp.reset()
        lp.set_target(0, FIG6_TARGET)
    q = asimo.rest_posture.copy()
    for _ in range(200):
        qdot = b.tick(q)
        assert qdot.shape == (asimo.nq,)
        np.testing.assert_array_equal(qdot, b.qdot)
        q_cmd = b.position_command()
        a.step()
        q = q_cmd
        np.testing.assert_array_equal(a.q, q)
    # tick does not move the plant: q is the last measured posture.
    b.tick(q)
    np.testing.assert_array_equal(b.q, q)


def test_reach_and_diagnostics(asimo):
    loop = sca.Loop(asimo)
    loop.set_target("l_hand", FIG6_TARGET)
    active, x = loop.targets
    assert active[asimo.effector_names.index("l_hand")] and x.shape == (len(asimo.effector_names), 3)
    seen_zones = set()
    for _ in range(1200):
        loop.step()
        seen_zones.add(loop.diagnostics["zone"])
    assert np.linalg.norm(loop.effector_position("l_hand") - FIG6_TARGET) < 1e-3
    d = loop.diagnostics
    assert d["zone"] in {"free", "warning", "yellow", "red"}
    assert "yellow" in seen_zones  # the Fig. 6 path crosses the torso's yellow zone
    assert d["has_pair"] and len(d["closest_pair"]) == 2 and all(n in asimo.link_names for n in d["closest_pair"])
    assert d["min_distance"] > sca.default_params()["red_zone"]
    ne = len(asimo.effector_names)
    assert d["interval_lo"].shape == (ne, 3) and d["interval_hi"].shape == (ne, 3)
    assert d["virtual_force"].shape == (3,) and d["q_centre"].shape == (asimo.nq,)
    assert d["walking"] is False and d["emergency_stop"] is False
    assert loop.nan_replaced == 0 and loop.limit_violations == 0
    loop.clear_target("l_hand")
    assert not loop.targets[0].any()


def test_step_n_and_reset(asimo):
    a, b = sca.Loop(asimo), sca.Loop(asimo)
    for lp in (a, b):
        lp.set_target("l_hand", FIG6_TARGET)
    a.step(50)
    for _ in range(50):
        b.step()
    np.testing.assert_array_equal(a.q, b.q)
    a.reset()
    np.testing.assert_array_equal(a.q, asimo.rest_posture)
    assert not a.targets[0].any()


def test_params_and_presets(asimo):
    loop = sca.Loop(asimo, params={"k": 10, "yellow_zone": 0.06}, preset="paper")
    assert loop.params["k"] == 10.0 and loop.params["yellow_zone"] == 0.06
    assert loop.params["approach_guard"] == 0.0  # the paper preset
    assert loop.controller == "nullspace-task-interval" and loop.backend == "ssl" and loop.dt == 0.005
    with pytest.raises(sca.InputError, match="params: unknown parameter 'nope'"):
        sca.Loop(asimo, params={"nope": 1.0})
    with pytest.raises(sca.InputError, match="params: k: must be >= 0, got -1"):
        sca.Loop(asimo, params={"k": -1.0})
    with pytest.raises(TypeError, match=r"params\['k'\]: expected a number"):
        sca.Loop(asimo, params={"k": "x"})
    with pytest.raises(sca.InputError, match="preset: unknown preset 'x'"):
        sca.Loop(asimo, preset="x")


def test_errors(asimo):
    with pytest.raises(sca.InputError, match="unknown controller 'nope'"):
        sca.Loop(asimo, controller="nope")
    with pytest.raises(sca.InputError, match="nope"):
        sca.Loop(asimo, backend="nope")
    with pytest.raises(sca.InputError, match="dt"):
        sca.Loop(asimo, dt=0.0)
    loop = sca.Loop(asimo)
    with pytest.raises(ValueError, match="q_measured: expected shape"):
        loop.tick(np.zeros(asimo.nq + 1))
    with pytest.raises(ValueError, match="q: expected shape"):
        loop.reset(np.zeros(1))
    with pytest.raises(ValueError, match="xyz: expected shape"):
        loop.set_target(0, [1.0, 2.0])
    with pytest.raises(ValueError, match="unknown effector 'nope'"):
        loop.set_target("nope", FIG6_TARGET)
    with pytest.raises(ValueError, match="out of range"):
        loop.set_target(99, FIG6_TARGET)
    with pytest.raises(TypeError):
        loop.tick("abc")
    with pytest.raises(ValueError):
        loop.step(-1)
    # A NaN posture does not crash: the loop's non-finite guard zeroes the command.
    qdot = loop.tick(np.full(asimo.nq, np.nan))
    assert np.all(np.isfinite(qdot))


def test_loop_keeps_its_robot_alive():
    loop = sca.Loop(sca.load_robot(str(ASIMO)))
    import gc

    gc.collect()
    loop.set_target(0, FIG6_TARGET)
    loop.step(10)
    assert loop.robot.nq == loop.q.shape[0]
