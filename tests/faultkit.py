"""Shared pieces of the fault tests (test_faults_*.py): a small site, robots, mission helpers
that read events as they come, and timing records printed for the report."""

from __future__ import annotations

import subprocess
import sys
import time

import yaml
from fleetproc import ROOT, Fleet, child_env, robot, wait_until

from fleet_bus.client import FleetClient, PlannerError
from protocol import messages as M

SITE = {"name": "faults", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2"]},
    {"name": "ws_table", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 200},
                {"name": "obj_vase", "position": "position#4", "weight": 300}]}
CUP_TO_2 = [M.GoalSpec.parse("obj_cup@position#2")]
POLISH_VASE = [M.GoalSpec.parse("polish:obj_vase")]


def arm(name: str = "ro_arm1", **kw) -> dict:
    return robot(name, "position#3", kind="arm",
                 skills=["pick(name)", "place(position#x)", "polish(name)"], **kw)


def dog(name: str = "ro_dog1", position: str = "position#1", **kw) -> dict:
    return robot(name, position, kind="dog", skills=["moveto(name, position#x)"], **kw)


def site_file(fleet: Fleet):
    path = fleet.tmp / "site.yaml"
    path.write_text(yaml.safe_dump(SITE))
    return path


def fleet_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=timeout)


def next_event(feed, mission_id: str, kind: str, timeout: float, **match) -> M.MissionEvent:
    """The mission's next event of this type (and these field values), or AssertionError."""
    deadline = time.monotonic() + timeout
    while (left := deadline - time.monotonic()) > 0:
        event = feed.get(left)
        if event is None or event.mission_id != mission_id or event.event.type != kind:
            continue
        if all(getattr(event.event, k, None) == v for k, v in match.items()):
            return event
    raise AssertionError(f"no {kind} event {match or ''} of {mission_id} within {timeout} s")


def final_status(client: FleetClient, mission_id: str, timeout: float = 90) -> M.MissionStatus:
    """The mission's status once it ended (a planner that is away meanwhile is waited for)."""
    got: list[M.MissionStatus] = []

    def ended() -> bool:
        try:
            got.append(client.status(mission_id, with_events=True))
        except PlannerError:
            return False
        return got[-1].state.finished

    assert wait_until(ended, timeout, step=0.2), got[-1] if got else "no planner answered"
    return got[-1]


def report(fault: str, detect_s: float | None, recover_s: float | None, ended: str) -> None:
    """One line per fault for the issue's closing note (pytest -s shows it)."""
    d = "-" if detect_s is None else f"{detect_s:.2f} s"
    r = "-" if recover_s is None else f"{recover_s:.2f} s"
    print(f"\nFAULT {fault}: detected after {d}, recovered after {r}, mission {ended}")
