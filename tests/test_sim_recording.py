"""A recording world that cannot render goes on simulating, says so, and still stops cleanly.
A child process with EGL made unusable (a vendor file that does not exist), a real zenoh session
and MuJoCo world."""

from __future__ import annotations

import subprocess
import sys

import pytest
from fleetproc import ROOT, child_env

pytest.importorskip("mujoco")

SCRIPT = """
import logging, sys, threading, time
from pathlib import Path
import sim_world
import zenoh
from fleet_cli.sitefiles import load_site
from sim_world.server import ServerOptions, WorldServer
from sim_world.world import World

logging.basicConfig(level=logging.INFO)
out = Path(sys.argv[1])
world = World(load_site("office"), seed=0)
config = zenoh.Config()
config.insert_json5("mode", '"peer"')
config.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
config.insert_json5("scouting/multicast/enabled", "false")
with zenoh.open(config) as session:
    server = WorldServer(session, world, ServerOptions(rtf=4.0, record=out, fps=10.0)).start()
    errors = []
    def run():
        try:
            server.run()
        except BaseException as exc:
            errors.append(exc)
    thread = threading.Thread(target=run)
    thread.start()
    time.sleep(1.5)
    server.stop.set()
    thread.join(10)
    server.close()
print("errors", errors, "t", round(world.time, 2))
"""


def test_a_world_without_gl_records_nothing_and_keeps_stepping(tmp_path):
    env = child_env(__EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "none.json"), MUJOCO_GL="egl")
    result = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path / "rec")], cwd=ROOT,
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    line = result.stdout.strip().splitlines()[-1]
    assert line.startswith("errors [] t "), line
    assert float(line.split()[-1]) > 1.0  # it kept stepping after the first frame failed
    assert "recording stops at t=" in result.stderr and "no final.png" in result.stderr
    assert not (tmp_path / "rec" / "mission.gif").exists()
