"""`cmake --install build --prefix P` installs a package /usr/bin/python3 imports from P."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def test_install_and_import(tmp_path):
    build = os.environ.get("SCA_BUILD_DIR")
    rel = os.environ.get("SCA_PYTHON_INSTALL_DIR")
    if not build or not rel or shutil.which("cmake") is None:
        pytest.skip("needs SCA_BUILD_DIR and SCA_PYTHON_INSTALL_DIR (set by ctest) and cmake")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    pkg = prefix / rel / "sca"
    assert (pkg / "__init__.py").is_file() and (pkg / "__init__.pyi").is_file() and (pkg / "py.typed").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(prefix / rel)
    out = subprocess.run([sys.executable, "-c", "import sca; print(sca.__file__); print(sca.load_robot(%r).nq)"
                          % str(Path(os.environ["SCA_SOURCE_DIR"]) / "models" / "asimo")],
                         check=True, capture_output=True, text=True, env=env, cwd=tmp_path).stdout.split()
    assert out[0].startswith(str(pkg)) and int(out[1]) > 0
    # The same relative folder under /usr/local is on this interpreter's path.
    import site

    assert str(Path("/usr/local") / rel) in site.getsitepackages()
