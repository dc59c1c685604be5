"""Shared fixtures of the Python module's tests (run by ctest -R python).

Environment (set by tests/python/CMakeLists.txt): PYTHONPATH to the build's
module, SCA_SOURCE_DIR (the checkout), SCA_SHARED_DIR (../shared), SCA_BINARY
(the `sca` executable, for the agreement tests against the C++ CLI).
"""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SCA_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SHARED_DIR = Path(os.environ.get("SCA_SHARED_DIR", SOURCE_DIR.parent / "shared"))
ASIMO = SOURCE_DIR / "models" / "asimo"
H1 = SHARED_DIR / "robots" / "unitree_h1"


def sca_binary():
    b = os.environ.get("SCA_BINARY") or str(SOURCE_DIR / "build" / "cli" / "sca")
    if not Path(b).is_file():
        pytest.skip(f"the sca executable is not at {b} (set SCA_BINARY)")
    return b


def run_cli(*args):
    """Runs `sca ARGS...`; exit code 0, or 1 (finished with safety failures, e.g. a baseline controller)."""
    r = subprocess.run([sca_binary(), *map(str, args)], capture_output=True, text=True)
    if r.returncode not in (0, 1):
        raise AssertionError(f"sca {' '.join(map(str, args))}: exit code {r.returncode}\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def asimo():
    import sca

    return sca.load_robot(str(ASIMO))


@pytest.fixture(scope="session")
def h1_model(tmp_path_factory):
    """unitree_h1 fitted with sca.fit(..., pairs=True) into a temporary model folder."""
    urdf = H1 / "h1_description" / "urdf" / "h1.urdf"
    if not urdf.is_file():
        pytest.skip(f"unitree_h1 not available: {urdf} is absent (../shared/robots)")
    import sca

    out = tmp_path_factory.mktemp("h1")
    # The URDF's package:// meshes resolve against the robot folder.
    shutil.copytree(H1 / "h1_description", out / "h1_description")
    sca.fit(str(out / "h1_description" / "urdf" / "h1.urdf"), str(out / "h1.collision.yaml"),
            package_paths=[str(out)], pairs=True)
    return out
