"""run.sh, the README's set-up: a bad Python override stops with a clear message."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def setup(**env):
    return subprocess.run(["bash", str(ROOT / "run.sh"), "setup"], capture_output=True, text=True,
                          timeout=60, env={**os.environ, **env})


def test_a_missing_python_override_is_refused_without_falling_back():
    out = setup(PYTHON="/nonexistent/python3.12")
    assert out.returncode == 1
    assert "PYTHON=/nonexistent/python3.12 is not a working Python 3.12" in out.stderr


def test_an_interpreter_that_is_not_3_12_is_refused(tmp_path):
    # answers the set-up's version probe as any other version would: exit 1
    other = tmp_path / "python3"
    other.write_text(f"#!/bin/sh\nexec {sys.executable} -c 'import sys; sys.exit(1)'\n")
    other.chmod(0o755)
    out = setup(PYTHON=str(other))
    assert out.returncode == 1 and "not a working Python 3.12" in out.stderr


def test_an_unknown_command_prints_usage():
    out = subprocess.run(["bash", str(ROOT / "run.sh"), "frobnicate"], capture_output=True,
                         text=True, timeout=30)
    assert out.returncode == 2 and "usage: ./run.sh" in out.stderr
