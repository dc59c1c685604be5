"""The README's Python example runs as written and prints what the README says."""
import contextlib
import io
import os
import re

from conftest import SOURCE_DIR


def test_readme_example_runs_and_prints_what_the_readme_quotes():
    text = (SOURCE_DIR / "README.md").read_text()
    m = re.search(r"## Python\n.*?```python\n(.*?)```", text, re.S)
    assert m, "README.md has a ## Python section with a python block"
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(SOURCE_DIR)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(m.group(1), "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = out.getvalue().splitlines()
    for line in printed:
        assert f"`{line}`" in text, f"the README does not quote the line it prints: {line!r}"
    assert len(printed) == 2
