"""sca.fit and sca.pairs: the same files as `sca fit` / `sca pairs`."""
import shutil

import pytest

import sca
from conftest import ASIMO, run_cli


def test_fit_equals_cli(tmp_path):
    urdf = ASIMO / "asimo.urdf"
    run_cli("fit", urdf, "-o", tmp_path / "cli.collision.yaml")
    text = sca.fit(str(urdf), str(tmp_path / "py.collision.yaml"))
    assert "wrote" in text
    assert (tmp_path / "py.collision.yaml").read_text() == (tmp_path / "cli.collision.yaml").read_text()


def test_fit_manifest_and_pairs(tmp_path):
    shutil.copy(ASIMO / "asimo.urdf", tmp_path / "asimo.urdf")
    sca.fit(str(tmp_path / "asimo.urdf"), str(tmp_path / "asimo.collision.yaml"), manifest=True)
    assert (tmp_path / "robot.yaml").is_file()
    cli = tmp_path / "cli"
    shutil.copytree(tmp_path, cli)
    text = sca.pairs(str(tmp_path), str(tmp_path / "asimo.srdf"), samples=200)
    assert "pairs enabled" in text
    run_cli("pairs", cli, "--samples", 200, "-o", cli / "asimo.srdf")
    assert (tmp_path / "asimo.srdf").read_text() == (cli / "asimo.srdf").read_text()
    assert (tmp_path / "robot.yaml").read_text() == (cli / "robot.yaml").read_text()
    r = sca.load_robot(str(tmp_path))
    assert r.nq > 0


def test_modeling_errors(tmp_path):
    with pytest.raises(sca.InputError, match="fit: URDF .* does not exist"):
        sca.fit(str(tmp_path / "none.urdf"), str(tmp_path / "x.yaml"))
    with pytest.raises(sca.InputError, match="-o: folder"):
        sca.fit(str(ASIMO / "asimo.urdf"), str(tmp_path / "no" / "x.yaml"))
    with pytest.raises(sca.InputError, match="--samples"):
        sca.pairs(str(ASIMO), str(tmp_path / "x.srdf"), samples=-1)
    with pytest.raises(sca.InputError, match="pairs"):
        sca.pairs(str(tmp_path / "none"), str(tmp_path / "x.srdf"))
