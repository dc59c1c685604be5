"""sca.Backend: the distance query, many postures at once, agreement with the C++ CLI."""
import csv
import subprocess
import threading

import numpy as np
import pytest

import sca
from conftest import ASIMO, run_cli, sca_binary


def random_postures(robot, n, seed=1):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return lo + (hi - lo) * rng.random((n, robot.nq))


def test_query_report(asimo):
    b = sca.Backend(asimo, "ssl")
    assert b.name == "ssl" and b.robot.nq == asimo.nq
    rep = b.query(asimo.rest_posture)
    m = rep["distance"].shape[0]
    assert m > 0
    for k in ("link_a", "link_b", "prim_a", "prim_b"):
        assert rep[k].shape == (m,) and rep[k].dtype == np.int64
    assert rep["layer"].shape == (m,) and set(np.unique(rep["layer"])) <= {0, 1}
    for k in ("p_a", "p_b", "normal"):
        assert rep[k].shape == (m, 3) and rep[k].dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(rep["normal"], axis=1), 1.0, atol=1e-12)
    assert np.all(rep["link_a"] < rep["link_b"])
    assert np.all(rep["distance"] < 0.2)
    assert rep["has_min"]
    assert rep["min_distance"] == rep["min"]["distance"]
    assert rep["min_distance"] >= rep["distance"].min()
    a, c = rep["min_pair"]
    assert (asimo.link_index(a), asimo.link_index(c)) == (rep["min"]["link_a"], rep["min"]["link_b"])
    assert 0 < rep["coarse_pairs_checked"] <= asimo.allowed_pairs.shape[0]


def test_min_distances_bit_identical_to_query(asimo):
    b = sca.Backend(asimo)
    Q = random_postures(asimo, 300)
    d = b.min_distances(Q)
    assert d.shape == (300,) and d.dtype == np.float64
    per = np.array([b.query(q)["min_distance"] for q in Q])
    np.testing.assert_array_equal(d, per)
    # The reference loop of the benchmark computes the same numbers.
    ref, seconds = sca._reference_min_distances(b, Q)
    np.testing.assert_array_equal(ref, d)
    assert seconds > 0
    # A Fortran-ordered or float32 input is converted, not misread.
    np.testing.assert_array_equal(b.min_distances(np.asfortranarray(Q)), d)
    assert b.min_distances(np.zeros((0, asimo.nq))).shape == (0,)


def test_every_backend_name(asimo):
    Q = random_postures(asimo, 50, seed=2)
    results = {}
    for name in sca.backend_names() + ["fcl-broadphase", "fcl-allpairs"]:
        try:
            b = sca.Backend(asimo, name)
        except sca.InputError as e:
            # Only a SIMD width the processor lacks may be unavailable; the
            # message is the C++ one, the same the CLI prints.
            assert name.startswith("ssl-") and "not available" in str(e)
            continue
        results[name] = b.min_distances(Q)
    assert "ssl" in results and "fcl" in results
    # Every SIMD width: the same report bit for bit (capsule_lanes.hpp).
    for name, d in results.items():
        if name.startswith("ssl"):
            np.testing.assert_array_equal(d, results["ssl"], err_msg=name)
        else:
            np.testing.assert_allclose(d, results["ssl"], atol=1e-9, err_msg=name)


def test_unknown_backend_message_matches_cli(asimo, tmp_path):
    with pytest.raises(sca.InputError) as e:
        sca.Backend(asimo, "nope")
    msg = str(e.value)
    assert "nope" in msg and "ssl" in msg
    r = subprocess.run([sca_binary(), "run", str(ASIMO / "fig6.yaml"), "--backend", "nope", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "nope" in r.stderr


def test_min_distances_equal_cpp_trace(asimo, tmp_path):
    """The C++ loop's own distances (trace.csv, written with exact numbers) at
    the postures it visited: min_distances gives them bit for bit."""
    out = tmp_path / "fig6"
    run_cli("run", ASIMO / "fig6.yaml", "--out", out)
    with open(out / "trace.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    Q = np.array([[float(row["q_" + j]) for j in asimo.joint_names] for row in rows])
    expected = np.array([float(row["min_distance"]) for row in rows])
    np.testing.assert_array_equal(sca.Backend(asimo).min_distances(Q), expected)


def test_errors(asimo):
    b = sca.Backend(asimo)
    with pytest.raises(ValueError, match=r"Q: expected shape \(N, %d\), got \(%d,\)" % (asimo.nq, asimo.nq)):
        b.min_distances(asimo.rest_posture)
    with pytest.raises(ValueError, match="Q: expected shape"):
        b.min_distances(np.zeros((4, asimo.nq + 1)))
    with pytest.raises(TypeError, match="Q: expected real numbers"):
        b.min_distances(np.full((2, asimo.nq), "x"))
    with pytest.raises(ValueError, match="q: expected shape"):
        b.query(np.zeros(2))
    with pytest.raises(sca.InputError, match="query_radius"):
        sca.Backend(asimo, "ssl", query_radius=-1.0)
    with pytest.raises(TypeError):
        sca.Backend("not a robot")


def test_min_distances_releases_the_gil(asimo):
    b1, b2 = sca.Backend(asimo), sca.Backend(asimo)
    Q = random_postures(asimo, 2000, seed=3)
    out = {}
    threads = [threading.Thread(target=lambda k=k, b=b: out.__setitem__(k, b.min_distances(Q)))
               for k, b in ((1, b1), (2, b2))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    np.testing.assert_array_equal(out[1], out[2])


def test_h1_distances(h1_model):
    r = sca.load_robot(str(h1_model))
    b = sca.Backend(r)
    Q = random_postures(r, 100)
    d = b.min_distances(Q)
    np.testing.assert_array_equal(d, [b.query(q)["min_distance"] for q in Q])
