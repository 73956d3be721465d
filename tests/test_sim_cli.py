"""`fleet sim` as a user runs it: a frame of a site, and clear errors for bad input."""

from __future__ import annotations

import subprocess
import sys

from fleetproc import ROOT, child_env


def fleet(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT,
                          env=child_env(), capture_output=True, text=True, timeout=timeout)


def test_sim_renders_a_frame_of_an_example_site(tmp_path):
    out = tmp_path / "office.png"
    result = fleet("sim", "--site", "office", "--frame", str(out))
    assert result.returncode == 0, result.stderr
    import imageio.v3 as iio

    img = iio.imread(out)
    assert img.shape == (600, 960, 3) and img.std() > 10


def test_sim_refuses_an_unknown_site_with_a_clear_error():
    result = fleet("sim", "--site", "atlantis")
    assert result.returncode == 2
    assert "SiteFileError" in result.stderr and "atlantis" in result.stderr


def test_sim_refuses_a_bad_rate():
    result = fleet("sim", "--site", "office", "--rtf", "-1")
    assert result.returncode == 2 and "rtf" in result.stderr.lower()
