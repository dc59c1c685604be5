"""sca.run_batch / sca.run_random against `sca batch` (episodes.csv and summary.json)."""
import csv
import json

import numpy as np
import pytest

import sca
from conftest import ASIMO, run_cli

TIMING_KEYS = {"wall_s"}


def read_cli(out):
    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(out / "summary.json") as f:
        summary = json.load(f)
    return rows, summary


def compare(rows, summary, py_summary, episodes):
    assert list(episodes.dtype.names) == list(rows[0].keys())
    assert len(episodes) == len(rows)
    for name in episodes.dtype.names:
        col = episodes[name]
        if col.dtype.kind == "U":
            assert list(col) == [r[name] for r in rows], name
        elif col.dtype.kind == "b":
            assert list(col.astype(int)) == [int(r[name]) for r in rows], name
        elif col.dtype.kind == "i":
            assert list(col) == [int(r[name]) for r in rows], name
        else:
            np.testing.assert_array_equal(col, np.array([float(r[name]) for r in rows]), err_msg=name)

    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items() if k not in TIMING_KEYS}
        return d

    assert strip(py_summary) == strip(summary)


def test_run_batch_equals_cli(tmp_path):
    f = ASIMO / "random-100.yaml"
    out = tmp_path / "cli"
    run_cli("batch", f, "--out", out, "--quiet")
    rows, summary = read_cli(out)
    py_summary, episodes = sca.run_batch(str(f), threads=2)
    compare(rows, summary, py_summary, episodes)
    assert py_summary["targets_reached"] == py_summary["targets_total"] == 200
    assert py_summary["red_zone_violations"] == 0


def test_run_random_equals_cli(tmp_path):
    out = tmp_path / "cli"
    run_cli("batch", "--robot", ASIMO, "--random", 6, "--seed", 7, "--duration", 2, "--out", out, "--quiet")
    rows, summary = read_cli(out)
    py_summary, episodes = sca.run_random(str(ASIMO), 6, 7, threads=1, duration=2.0)
    compare(rows, summary, py_summary, episodes)


def test_overrides_equal_cli(tmp_path):
    f = ASIMO / "fig6.yaml"
    out = tmp_path / "cli"
    run_cli("batch", f, "--controller", "none", "--param", "k=10", "--out", out, "--quiet")
    rows, summary = read_cli(out)
    py_summary, episodes = sca.run_batch(str(f), controller="none", params={"k": 10})
    compare(rows, summary, py_summary, episodes)
    assert py_summary["controller"] == "none"


def test_batch_errors(tmp_path):
    with pytest.raises(sca.InputError, match="does not exist|cannot"):
        sca.run_batch(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: .\nnot_a_key: 1\n")
    with pytest.raises(sca.InputError, match=r"bad.yaml:\d+:\d+: "):
        sca.run_batch(str(bad))
    with pytest.raises(sca.InputError, match="unknown controller"):
        sca.run_batch(str(ASIMO / "fig6.yaml"), controller="nope")
    with pytest.raises(sca.InputError, match="threads"):
        sca.run_batch(str(ASIMO / "fig6.yaml"), threads=-1)
    with pytest.raises(sca.InputError, match="n: must be"):
        sca.run_random(str(ASIMO), 0, 1)
    with pytest.raises(sca.InputError, match="robot model"):
        sca.run_random(str(tmp_path / "nothing"), 3, 1)
