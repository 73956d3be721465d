"""Missions through the whole distributed runtime: router, planner (symbolic), observer, agents,
each an OS process, loopback only. Goals are given structured (`obj_cup@position#2`) so the
planner needs no language model."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest
import yaml
from fleetproc import ROOT, Fleet, child_env, robot, wait_until

from fleet_bus.client import FleetClient
from fleet_bus.zenoh_config import DEFAULT_LEASE_S
from fleet_observer.store import Store
from protocol import messages as M
from protocol.keys import Keys

SITE = {"name": "test", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2"]},
    {"name": "ws_table", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 200}]}
ARM = robot("ro_arm1", "position#3", kind="arm", skills=["pick(name)", "place(position#x)"])
CUP_TO_2 = [M.GoalSpec.parse("obj_cup@position#2")]
REFERENCE = ["ro_dog1.moveto(none, position#3)", "ro_arm1.pick(obj_cup)",
             "ro_arm1.place(position#3)", "ro_dog1.moveto(obj_cup, position#2)", "endPlanning()"]


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        yield f


def dog(name: str, position: str = "position#1", **kw) -> dict:
    return robot(name, position, kind="dog", skills=["moveto(name, position#x)"], **kw)


def site_file(fleet: Fleet):
    path = fleet.tmp / "site.yaml"
    path.write_text(yaml.safe_dump(SITE))
    return path


def fleet_cli(fleet: Fleet, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=timeout)


def run_mission(client: FleetClient, goals=CUP_TO_2, timeout: float = 60, **kw) -> M.MissionStatus:
    accepted = client.submit(M.MissionRequest(goals=goals, **kw))
    done: list[M.MissionStatus] = []
    assert wait_until(lambda: done.append(client.status(accepted.mission_id, with_events=True))
                      or done[-1].state.finished, timeout, step=0.1), done[-1]
    return done[-1]


def test_full_mission_recorded_and_caught_up_after_observer_restart(fleet):
    db = fleet.tmp / "fleet.db"
    procs = [fleet.router(wait=False), observer := fleet.observer(db, wait=False),
             planner := fleet.planner(site_file(fleet), wait=False),
             fleet.agents(dog("ro_dog1"), robot("ro_drone1", "position#2", kind="drone",
                                                skills=["moveto(name, position#x)"], workload=100),
                          wait=False),
             fleet.agents(ARM, wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_drone1", "ro_arm1")
    reference = fleet.tmp / "ref.txt"
    reference.write_text("\n".join(REFERENCE))
    out = fleet_cli(fleet, "mission", "--goal", "obj_cup@position#2", "--wait", "--reference",
                    str(reference), "--connect", fleet.endpoint, "--namespace", fleet.namespace)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "ended succeeded" in out.stdout
    client = FleetClient(fleet.session(), Keys(fleet.namespace))
    [first] = client.missions()
    status = client.status(first.mission_id, with_events=True)
    assert wait_until(lambda: _stored(db, first.mission_id) == len(status.events), 20)
    with Store.reader(db) as store:
        steps = store.steps(first.mission_id)
        dispatched = [e for e in status.events if e.event.type == "dispatched"]
        assert len(steps) == len(dispatched) and all(s.finished_at for s in steps)
        assert [s.action for s in steps if s.ok] == status.executed
        assert store.mission(first.mission_id).reference_plan == REFERENCE
        assert {r["name"] for r in store.robots() if r["alive"]} == {"ro_dog1", "ro_drone1", "ro_arm1"}
    report = fleet_cli(fleet, "report", first.mission_id, "--db", str(db), "--out",
                       str(fleet.tmp / "gantt.png"))
    assert report.returncode == 0, report.stderr
    assert "RPAS" in report.stdout and (fleet.tmp / "gantt.png").stat().st_size > 1000
    # the observer is down for a whole mission, then catches up by asking the planner
    observer.kill()
    second = run_mission(client)
    assert second.state == M.MissionState.SUCCEEDED
    assert second.executed == []  # the planner remembers the first mission left the cup there
    fleet.observer(db)
    assert wait_until(lambda: _stored(db, second.mission_id) == len(second.events), 30)
    assert _stored(db, first.mission_id) == len(status.events)  # nothing recorded was lost


def _stored(db, mission_id: str) -> int:
    with Store.reader(db) as store:
        return len(store.seqs(mission_id))


def test_hot_added_agent_is_used_by_the_next_mission(fleet):
    procs = [fleet.router(wait=False), planner := fleet.planner(site_file(fleet), wait=False),
             fleet.agents(dog("ro_dog1"), wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1")
    client = FleetClient(fleet.session(), Keys(fleet.namespace))
    without_arm = run_mission(client)
    assert without_arm.state == M.MissionState.IMPRACTICAL, without_arm
    fleet.agents(ARM)  # joins the running fleet; nothing is restarted
    fleet.joined(planner, "ro_arm1")
    with_arm = run_mission(client)
    assert with_arm.state == M.MissionState.SUCCEEDED, with_arm.reason
    assert any(a.startswith("ro_arm1.") for a in with_arm.executed)


def test_agent_killed_during_a_skill_fails_the_step_and_the_mission_replans(fleet):
    db = fleet.tmp / "fleet.db"
    # No grace period: this test is about failing at once (test_faults_link.py: the grace).
    procs = [fleet.router(wait=False), fleet.observer(db, wait=False),
             planner := fleet.planner(site_file(fleet), "--link-grace-s", "0", wait=False),
             victim := fleet.agents(dog("ro_dog1", durations={"moveto": 30.0}), wait=False),
             fleet.agents(ARM, wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_arm1")
    session = fleet.session()
    client = FleetClient(session, Keys(fleet.namespace))
    with client.events() as feed:
        accepted = client.submit(M.MissionRequest(goals=CUP_TO_2))
        first = _next(feed, accepted.mission_id, "dispatched", 30)
        if first.event.call.robot != "ro_dog1":  # parallel steps: the arm's pick may go first
            first = _next(feed, accepted.mission_id, "dispatched", 30)
        assert first.event.call.robot == "ro_dog1"
        fleet.agents(dog("ro_dog2", position="position#2"))  # a spare joins meanwhile
        fleet.joined(planner, "ro_dog2")
        t0 = time.monotonic()
        victim.popen.kill()
        failed = _next(feed, accepted.mission_id, "result", DEFAULT_LEASE_S + 1.0,
                       step=first.event.step)
        print(f"\nstep failed {time.monotonic() - t0:.2f} s after SIGKILL")
    assert failed.event.result.code == "robot_lost", failed
    status = run_status(client, accepted.mission_id)
    assert status.state.finished and status.reason
    if status.state == M.MissionState.SUCCEEDED:
        assert any(a.startswith("ro_dog2.") for a in status.executed)
    assert wait_until(lambda: _stored(db, accepted.mission_id) == len(status.events), 20)


def _next(feed, mission_id: str, kind: str, timeout: float,
          step: int | None = None) -> M.MissionEvent:
    deadline = time.monotonic() + timeout
    while (left := deadline - time.monotonic()) > 0:
        event = feed.get(left)
        if event is not None and event.mission_id == mission_id and event.event.type == kind \
                and step in (None, getattr(event.event, "step", None)):
            return event
    raise AssertionError(f"no {kind} event within {timeout} s")


def run_status(client: FleetClient, mission_id: str, timeout: float = 60) -> M.MissionStatus:
    got: list[M.MissionStatus] = []
    assert wait_until(lambda: got.append(client.status(mission_id, with_events=True))
                      or got[-1].state.finished, timeout, step=0.1)
    return got[-1]


def test_cancel_stops_the_running_skill_then_missions_run_concurrently(fleet):
    procs = [fleet.router(wait=False),
             planner := fleet.planner(site_file(fleet), "--max-missions", "2", wait=False),
             slow := fleet.agents(dog("ro_dog1", durations={"moveto": 30.0}), wait=False),
             fleet.agents(ARM, wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_arm1")
    client = FleetClient(fleet.session(), Keys(fleet.namespace))
    with client.events() as feed:
        accepted = client.submit(M.MissionRequest(goals=CUP_TO_2))
        first = _next(feed, accepted.mission_id, "dispatched", 30)
        while first.event.call.robot != "ro_dog1":  # the arm's pick may be dispatched first
            first = _next(feed, accepted.mission_id, "dispatched", 30)
        out = fleet_cli(fleet, "cancel", accepted.mission_id, "--connect", fleet.endpoint,
                        "--namespace", fleet.namespace)
        assert out.returncode == 0, out.stdout + out.stderr
        result = _next(feed, accepted.mission_id, "result", 20)
        while result.event.step != first.event.step:  # the arm's pick runs alongside (parallel)
            result = _next(feed, accepted.mission_id, "result", 20)
    assert result.event.result.code == "cancelled"
    status = run_status(client, accepted.mission_id, 30)
    assert status.state == M.MissionState.CANCELLED and "operator" in status.reason
    listing = fleet_cli(fleet, "missions", "--connect", fleet.endpoint, "--namespace",
                        fleet.namespace)
    assert accepted.mission_id in listing.stdout and "cancelled" in listing.stdout
    # three missions on two slots sharing the robots: each ends, with a reason
    assert slow.stop() == 0  # the slow dog leaves, a quick one joins
    fleet.agents(dog("ro_dog2", position="position#2"))
    fleet.joined(planner, "ro_dog2")
    ids = [client.submit(M.MissionRequest(goals=CUP_TO_2)).mission_id for _ in range(3)]
    results: dict[str, M.MissionStatus] = {}
    threads = [threading.Thread(target=lambda i=i: results.__setitem__(i, run_status(client, i, 120)))
               for i in ids]
    for t in threads:
        t.start()
    for t in threads:
        t.join(150)
    assert len(results) == 3 and all(s.state.finished and s.reason for s in results.values())
