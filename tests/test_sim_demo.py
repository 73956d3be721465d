"""`fleet demo` end to end: every role as its own process, four missions in simulation (the
legged dog and a wheeled car carry, two arms pick, place and wipe)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from fleetproc import ROOT, child_env

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_demo_runs_the_office_scenario_and_writes_its_media(tmp_path):
    run = tmp_path / "demo"
    result = subprocess.run([sys.executable, "-m", "fleet_cli", "demo", "--out", str(run),
                             "--fps", "0.5"], cwd=ROOT, env=child_env(), capture_output=True,
                            text=True, timeout=280)
    out = result.stdout
    assert result.returncode == 0, out[-3000:] + result.stderr[-2000:]
    assert "demo succeeded" in out
    for step in ("ro_dog1.moveto(obj_tissue", "ro_arm2.pick(obj_tissue)", "ro_arm1.pick(obj_cup)",
                 "ro_car1.moveto(obj_stapler", "ro_arm2.pick(obj_stapler)",
                 "ro_arm1.wipe(obj_coffee)"):
        assert step in out, step
    downs = [line.split() for line in out.splitlines() if line.startswith("down ")]
    assert len(downs) == 5, out[-1500:]  # every process stopped cleanly (zenohd: by its SIGTERM)
    assert all(d[-1] == "0" for d in downs if d[1] != "router"), downs
    assert "after SIGTERM" not in out, out[-1500:]  # no process had to be killed
    for name in ("mission1-gantt.png", "mission4-gantt.png", "fleet.db"):
        assert (run / name).is_file(), name
    world_log = (run / "world.log").read_text(errors="replace")
    if "recording stops" in world_log:  # no GL here: the world went on without pictures
        pytest.skip(world_log[world_log.index("recording stops"):][:300])
    for name in ("mission.gif", "final.png", "frame_00.png"):
        assert (run / name).is_file(), f"{name} missing\n{out[-1500:]}\nworld.log:\n{world_log[-2000:]}"
