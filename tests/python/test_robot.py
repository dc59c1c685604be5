"""sca.load_robot and the kinematics."""
import numpy as np
import pytest

import sca
from conftest import ASIMO


def test_robot_properties(asimo):
    r = asimo
    assert r.nq == len(r.joint_names) > 0
    for a in (r.lower, r.upper, r.velocity_limits, r.rest_posture):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (r.nq,)
    assert np.all(r.lower <= r.rest_posture) and np.all(r.rest_posture <= r.upper)
    assert np.all(r.velocity_limits > 0)
    assert "l_hand" in r.effector_names
    assert r.effector_links.shape == (len(r.effector_names),)
    assert len(r.link_names) > r.nq // 2
    for layer in (r.coarse, r.fine):
        n = layer["radius"].shape[0]
        assert n > 0
        assert layer["p0"].shape == (n, 3) and layer["p1"].shape == (n, 3)
        assert layer["link"].shape == (n,) and layer["link"].dtype == np.int64
        assert np.all(layer["radius"] >= 0)
        assert np.all((layer["link"] >= 0) & (layer["link"] < len(r.link_names)))
    assert r.fine["radius"].shape[0] >= r.coarse["radius"].shape[0]
    assert r.allowed_pairs.ndim == 2 and r.allowed_pairs.shape[1] == 2
    assert np.all(r.allowed_pairs[:, 0] < r.allowed_pairs[:, 1])
    assert r.link_index("l_hand") == r.link_names.index("l_hand")
    assert "sca.Robot" in repr(r)


def test_forward_kinematics(asimo):
    r = asimo
    X = r.forward_kinematics(r.rest_posture)
    assert X.shape == (len(r.link_names), 4, 4) and X.dtype == np.float64
    np.testing.assert_array_equal(X[:, 3, :], np.tile([0.0, 0.0, 0.0, 1.0], (len(r.link_names), 1)))
    R = X[:, :3, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    # A list of numbers works as well as an array; an integer array is converted.
    np.testing.assert_array_equal(r.forward_kinematics(list(r.rest_posture)), X)
    np.testing.assert_array_equal(r.forward_kinematics(np.zeros(r.nq, dtype=np.int32)),
                                  r.forward_kinematics(np.zeros(r.nq)))


def test_point_jacobian_matches_finite_differences(asimo):
    r = asimo
    rng = np.random.default_rng(1)
    q = r.rest_posture + 0.1 * rng.standard_normal(r.nq)
    q = np.clip(q, r.lower, r.upper)
    link = r.link_index("l_hand")
    X = r.forward_kinematics(q)[link]
    offset_L = np.array([0.02, -0.01, 0.03])
    p_W = X[:3, :3] @ offset_L + X[:3, 3]
    J = r.point_jacobian(q, "l_hand", p_W)
    assert J.shape == (3, r.nq)
    np.testing.assert_array_equal(J, r.point_jacobian(q, link, p_W))
    h = 1e-6
    for i in range(r.nq):
        dq = np.zeros(r.nq)
        dq[i] = h
        Xp = r.forward_kinematics(q + dq)[link]
        Xm = r.forward_kinematics(q - dq)[link]
        fd = ((Xp[:3, :3] @ offset_L + Xp[:3, 3]) - (Xm[:3, :3] @ offset_L + Xm[:3, 3])) / (2 * h)
        np.testing.assert_allclose(J[:, i], fd, atol=1e-7)
    G = r.geometric_jacobian(q, "l_hand")
    assert G.shape == (6, r.nq)
    np.testing.assert_array_equal(G[:3], r.point_jacobian(q, "l_hand", r.forward_kinematics(q)[link][:3, 3]))


def test_shape_and_dtype_errors(asimo):
    r = asimo
    with pytest.raises(ValueError, match=rf"q: expected shape \({r.nq},\), got \(3,\)"):
        r.forward_kinematics(np.zeros(3))
    with pytest.raises(ValueError, match=r"got \(2, %d\)" % r.nq):
        r.forward_kinematics(np.zeros((2, r.nq)))
    with pytest.raises(TypeError, match="q: expected real numbers"):
        r.forward_kinematics(np.array(["a"] * r.nq))
    with pytest.raises(TypeError, match="q: expected real numbers"):
        r.forward_kinematics(np.zeros(r.nq, dtype=complex))
    with pytest.raises(TypeError, match="q: expected real numbers"):
        r.forward_kinematics(object())
    with pytest.raises(TypeError, match="q: expected an array of numbers"):
        r.forward_kinematics([[1.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match="point_W: expected shape"):
        r.point_jacobian(r.rest_posture, "l_hand", np.zeros(4))
    with pytest.raises(ValueError, match="unknown link 'nope'"):
        r.point_jacobian(r.rest_posture, "nope", np.zeros(3))
    with pytest.raises(ValueError, match="out of range"):
        r.point_jacobian(r.rest_posture, 10_000, np.zeros(3))
    with pytest.raises(TypeError, match="link name"):
        r.point_jacobian(r.rest_posture, 1.5, np.zeros(3))


def test_load_errors(tmp_path):
    with pytest.raises(sca.InputError) as e:
        sca.load_robot(str(tmp_path / "missing"))
    assert isinstance(e.value, ValueError)
    assert "\n" not in str(e.value) and str(e.value)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "robot.yaml").write_text("urdf: nothing.urdf\ncollision: nothing.yaml\n")
    with pytest.raises(sca.InputError, match=r"robot.yaml:1: missing key"):
        sca.load_robot(str(bad))


def test_names_and_docstrings():
    assert sca.backend_names()[0] == "ssl"
    assert "nullspace-task-interval" in sca.controller_names()
    assert set(sca.preset_names()) >= {"paper", "full"}
    p = sca.default_params()
    assert p["yellow_zone"] == 0.05 and p["red_zone"] == 0.003
    for name in sca.__all__:
        obj = getattr(sca, name)
        assert obj.__doc__, name
        for attr in vars(obj) if isinstance(obj, type) and obj is not sca.InputError else []:
            if not attr.startswith("_"):
                assert getattr(obj, attr).__doc__, f"{name}.{attr}"
    assert sca.__version__


def test_stub_file_is_beside_the_module():
    import pathlib

    pkg = pathlib.Path(sca.__file__).parent
    stub = pkg / "__init__.pyi"
    assert stub.is_file() and (pkg / "py.typed").is_file()
    text = stub.read_text()
    for name in sca.__all__:
        assert name in text, name


def test_h1_loads_and_moves(h1_model):
    r = sca.load_robot(str(h1_model))
    assert r.nq > 10 and len(r.effector_names) >= 2
    X = r.forward_kinematics(r.rest_posture)
    assert X.shape == (len(r.link_names), 4, 4)
    b = sca.Backend(r)
    rep = b.query(r.rest_posture)
    assert rep["has_min"] and rep["min_distance"] > 0.0
    loop = sca.Loop(r)
    loop.step()
    target = loop.effector_position(0) + np.array([0.05, 0.0, 0.05])
    loop.set_target(0, target)
    loop.step(600)
    assert not loop.diagnostics["emergency_stop"]
    assert np.linalg.norm(loop.effector_position(0) - target) < 0.05
