"""sca.fit and sca.pairs: the same files as `sca fit` / `sca pairs`."""
import shutil

import pytest

import sca
from conftest import ASIMO, H1, run_cli

# A small arm with primitive collision geometry (ASIMO's URDF has none).
TOY_URDF = """<?xml version="1.0"?>
<robot name="toy">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.4"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="1" velocity="2"/></joint>
  <link name="upper"><collision><origin xyz="0 0 0.15"/>
    <geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="2"/></joint>
  <link name="lower"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.05"/></geometry></collision></link>
</robot>
"""


def test_fit_equals_cli(tmp_path):
    urdf = tmp_path / "toy.urdf"
    urdf.write_text(TOY_URDF)
    run_cli("fit", urdf, "-o", tmp_path / "cli.collision.yaml")
    text = sca.fit(str(urdf), str(tmp_path / "py.collision.yaml"))
    assert "wrote" in text and "3 links with geometry" in text
    assert (tmp_path / "py.collision.yaml").read_text() == (tmp_path / "cli.collision.yaml").read_text()


def test_fit_manifest_and_pairs_equal_cli(tmp_path):
    if not (H1 / "h1_description").is_dir():
        pytest.skip(f"unitree_h1 not available: {H1} is absent (../shared/robots)")
    py, cli = tmp_path / "py", tmp_path / "cli"
    for d in (py, cli):
        shutil.copytree(H1 / "h1_description", d / "h1_description")
    sca.fit(str(py / "h1_description/urdf/h1.urdf"), str(py / "h1.collision.yaml"), package_paths=[str(py)],
            manifest=True)
    run_cli("fit", cli / "h1_description/urdf/h1.urdf", "--package-path", cli, "-o", cli / "h1.collision.yaml",
            "--manifest")
    text = sca.pairs(str(py), str(py / "h1.srdf"), samples=300, seed=3)
    assert "pairs enabled" in text
    run_cli("pairs", cli, "--samples", 300, "--seed", 3, "-o", cli / "h1.srdf")
    for f in ("h1.collision.yaml", "h1.srdf", "robot.yaml"):
        assert (py / f).read_text() == (cli / f).read_text().replace(str(cli), str(py)), f
    assert sca.load_robot(str(py)).nq > 10


def test_modeling_errors(tmp_path):
    with pytest.raises(sca.InputError, match="fit: URDF .* does not exist"):
        sca.fit(str(tmp_path / "none.urdf"), str(tmp_path / "x.yaml"))
    with pytest.raises(sca.InputError, match="-o: folder"):
        sca.fit(str(ASIMO / "asimo.urdf"), str(tmp_path / "no" / "x.yaml"))
    with pytest.raises(sca.InputError, match="--up-axis"):
        sca.fit(str(ASIMO / "asimo.urdf"), str(tmp_path / "x.yaml"), up_axis="sideways")
    with pytest.raises(sca.InputError, match="--samples"):
        sca.pairs(str(ASIMO), str(tmp_path / "x.srdf"), samples=-1)
    with pytest.raises(sca.InputError, match="pairs"):
        sca.pairs(str(tmp_path / "none"), str(tmp_path / "x.srdf"))
