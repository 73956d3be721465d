"""Planner faults, with real processes on loopback (issue 14): a skill the robot lacks, a
planner SIGKILLed with a standby running, a planner restarted on its store, and missions no
planner knows any more. Each fault prints its time to detect and to recover (pytest -s)."""

from __future__ import annotations

import re
import subprocess
import sys
import time

import pytest
from faultkit import (
    CUP_TO_2,
    POLISH_VASE,
    arm,
    dog,
    final_status,
    fleet_cli,
    next_event,
    report,
    site_file,
)
from fleetproc import ROOT, Fleet, child_env, wait_until

from fleet_bus.client import FleetClient
from fleet_observer.orphans import ORPHAN_REASON
from fleet_observer.store import Store
from protocol import messages as M
from protocol.codec import decode, encode
from protocol.keys import Keys


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        yield f


def _ask(session, key: str, payload: bytes | None = None, timeout: float = 5.0):
    t0 = time.perf_counter()
    replies = list(session.get(key, payload=payload, timeout=timeout))
    return replies, time.perf_counter() - t0


def test_a_skill_the_robot_lacks_gets_not_found_at_once(fleet):
    fleet.router()
    fleet.agents(arm())
    session, keys = fleet.session(), Keys(fleet.namespace)
    call = M.ToolCall(call_id="c1", robot="ro_arm1", skill="fly", args=[])
    _ask(session, keys.robot_skill("ro_arm1", "fly"), encode(call))  # routes are set up
    replies, took = _ask(session, keys.robot_skill("ro_arm1", "fly"), encode(call))
    assert len(replies) == 1 and replies[0].err is not None, replies
    error = decode(replies[0].err.payload.to_bytes(), M.ErrorReply)
    assert error.code == M.ErrorCode.NOT_FOUND and "fly" in error.message, error
    assert took < 1.0, f"not_found took {took:.3f} s"  # the figure is reported, not tuned
    unknown, _ = _ask(session, keys.robot_result("ro_arm1", "never-sent"))
    assert decode(unknown[0].err.payload.to_bytes(), M.ErrorReply).code == M.ErrorCode.NOT_FOUND
    report("skill the robot lacks", took, None, f"not_found in {took * 1e3:.1f} ms")


@pytest.mark.slow
def test_planner_killed_with_a_standby_running_the_standby_takes_over(fleet):
    site = site_file(fleet)
    procs = [fleet.router(wait=False), fleet.agents(dog(durations={"moveto": 4.0}), wait=False),
             fleet.agents(arm(), wait=False)]
    fleet.ready(*procs)
    active = fleet.planner(site, "--db", str(fleet.tmp / "a.db"))
    standby = fleet.planner(site, "--db", str(fleet.tmp / "b.db"), standby=True)
    fleet.joined(active, "ro_dog1", "ro_arm1")
    client = FleetClient(fleet.session(), Keys(fleet.namespace))
    first = client.submit(M.MissionRequest(goals=POLISH_VASE)).mission_id
    assert final_status(client, first).state == M.MissionState.SUCCEEDED
    with client.events() as feed:
        follower = subprocess.Popen(  # the operator follows the mission across the failover
            [sys.executable, "-m", "fleet_cli", "mission", "--goal", "obj_cup@position#2",
             "--wait", "--connect", fleet.endpoint, "--namespace", fleet.namespace], cwd=ROOT,
            env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        moving = None
        deadline = time.monotonic() + 30
        while moving is None and time.monotonic() < deadline:
            event = feed.get(1.0)
            if event is not None and event.mission_id != first and event.event.type == "dispatched":
                moving = event
        assert moving is not None, "the second mission never dispatched"
        t0 = time.monotonic()
        active.kill()
        assert standby.wait_log("taking over", 15), standby.log()
        detected = time.monotonic() - t0
        out, _ = follower.communicate(timeout=90)
        recovered = time.monotonic() - t0
    assert follower.returncode == 0, out
    status = final_status(client, moving.mission_id)
    assert status.state == M.MissionState.SUCCEEDED, status.reason
    assert status.planner and status.planner in standby.log()
    listing = fleet_cli("missions", "--connect", fleet.endpoint, "--namespace", fleet.namespace)
    assert first in listing.stdout and moving.mission_id in listing.stdout, listing.stdout
    assert f"answered by planner {status.planner}" in re.sub(r"\s+", " ", listing.stdout)
    report("planner SIGKILL with a standby", detected, recovered, status.state.value)


@pytest.mark.slow
def test_planner_restarted_on_its_store_keeps_history_belief_and_the_running_mission(fleet):
    site, db = site_file(fleet), str(fleet.tmp / "planner.db")
    procs = [fleet.router(wait=False), fleet.agents(dog(), wait=False),
             fleet.agents(arm(durations={"polish": 4.0}), wait=False)]
    fleet.ready(*procs)
    first_planner = fleet.planner(site, "--db", db)
    fleet.joined(first_planner, "ro_dog1", "ro_arm1")
    session = fleet.session()
    client, keys = FleetClient(session, Keys(fleet.namespace)), Keys(fleet.namespace)
    moved = client.submit(M.MissionRequest(goals=CUP_TO_2)).mission_id
    assert final_status(client, moved).state == M.MissionState.SUCCEEDED
    with client.events() as feed:
        polish = client.submit(M.MissionRequest(goals=POLISH_VASE)).mission_id
        next_event(feed, polish, "dispatched", 30)
    t0 = time.monotonic()
    first_planner.kill()
    fleet.planner(site, "--db", db)
    ready = time.monotonic() - t0
    history = client.status(moved, with_events=True)
    assert history.state == M.MissionState.SUCCEEDED and history.events
    [rep] = list(session.get(keys.planner_belief(), timeout=5))
    belief = decode(rep.ok.payload.to_bytes(), M.BeliefSnapshot)
    cup = next(o for o in belief.objects if o.name == "obj_cup")
    assert cup.position == "position#2", belief  # where the first mission left it, not the site
    status = final_status(client, polish)
    assert status.state == M.MissionState.SUCCEEDED or status.reason == "planner restarted", status
    report("planner restart without a standby", ready, time.monotonic() - t0, status.state.value)


@pytest.mark.slow
def test_the_observer_closes_missions_no_planner_knows_any_more(fleet):
    db, site = fleet.tmp / "observer.db", site_file(fleet)
    procs = [fleet.router(wait=False), fleet.agents(arm(durations={"polish": 30.0}), wait=False)]
    fleet.ready(*procs)
    fleet.observer(db)
    planner = fleet.planner(site)  # no store: a restart forgets
    fleet.joined(planner, "ro_arm1")
    client = FleetClient(fleet.session(), Keys(fleet.namespace))
    with client.events() as feed:
        mission = client.submit(M.MissionRequest(goals=POLISH_VASE)).mission_id
        next_event(feed, mission, "dispatched", 30)

    def stored(state: str, reason: str = "") -> bool:
        with Store.reader(db) as store:
            row = store.mission(mission)
        return row is not None and row.state == state and reason in row.reason

    assert wait_until(lambda: stored("running"), 20), "the observer never recorded the mission"
    planner.kill()
    fleet.planner(site)
    t0 = time.monotonic()

    def closed() -> bool:
        return stored("failed", ORPHAN_REASON)

    assert wait_until(closed, 20), "the observer kept the mission running"
    report("mission no planner knows", time.monotonic() - t0, None, "failed: " + ORPHAN_REASON)
