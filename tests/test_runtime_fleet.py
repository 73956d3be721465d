"""Agents and a router as OS processes: namespaces, SIGKILL, router restart (loopback only)."""

from __future__ import annotations

import threading
import time

import pytest
import yaml
from fleetproc import Fleet, robot, wait_until

from fleet_bus.client import FleetClient
from fleet_bus.zenoh_config import DEFAULT_LEASE_S
from protocol import messages as M
from protocol.codec import encode
from protocol.keys import Keys
from protocol.messages import ToolCall

SITE = {"workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                       {"name": "ws_table", "positions": ["position#3"]}],
        "objects": [{"name": "obj_cup", "position": "position#3", "weight": 200}]}


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        yield f


def test_two_namespaces_on_one_router_do_not_see_each_other(fleet):
    other = f"{fleet.namespace}-b"
    fleet.ready(fleet.router(wait=False),
                fleet.agents(robot("ro_dog1", "position#1"), robot("ro_arm1", "position#2"),
                             wait=False),
                fleet.agents(robot("ro_dog1", "position#7"), namespace=other, wait=False))
    mine, theirs = fleet.registry(), fleet.registry(other)
    assert mine.wait_for(lambda r: len(r) == 2, 20)
    assert theirs.wait_for(lambda r: len(r) == 1, 20)
    # a barrier instead of a pause: a robot joining `other` now reaches their registry; had it
    # leaked, it would have reached ours on the same path by then
    with fleet.session().liveliness().declare_token(Keys(other).robot_alive("ro_car9")):
        assert wait_until(lambda: theirs.entry("ro_car9") is not None, 10)  # joined, no card
        assert mine.entry("ro_car9") is None
    assert sorted(mine.robots()) == ["ro_arm1", "ro_dog1"]
    assert mine.card("ro_dog1").position == "position#1"
    assert theirs.card("ro_dog1").position == "position#7"


def test_sigkill_withdraws_the_token_within_the_lease(fleet):
    procs = [fleet.router(wait=False),
             victim := fleet.agents(robot("ro_dog1", "position#1", durations={"moveto": 30.0}),
                                    wait=False),
             fleet.agents(robot("ro_arm1", "position#2"), wait=False)]
    fleet.ready(*procs)
    reg = fleet.registry()
    assert reg.wait_for(lambda r: len(r) == 2, 20)
    session = fleet.session()
    replies: list = []
    call = ToolCall(call_id="long", robot="ro_dog1", skill="moveto", args=["none", "position#3"])
    getter = threading.Thread(target=lambda: replies.extend(session.get(
        Keys(fleet.namespace).robot_skill("ro_dog1", "moveto"), payload=encode(call),
        timeout=40)))
    getter.start()
    assert wait_until(lambda: _busy(reg, "ro_dog1"), 5)
    lost = threading.Event()
    reg.watch("ro_dog1", lambda _n: lost.set())
    t0 = time.monotonic()
    victim.popen.kill()
    assert lost.wait(DEFAULT_LEASE_S + 1.0)
    print(f"\ntoken gone {time.monotonic() - t0:.3f} s after SIGKILL (lease {DEFAULT_LEASE_S} s)")
    getter.join(DEFAULT_LEASE_S + 2)
    assert not getter.is_alive() and not replies  # the call ends, unanswered, with the robot
    assert sorted(reg.robots()) == ["ro_arm1"]


def _busy(reg, name: str) -> bool:
    entry = reg.robots().get(name)
    return bool(entry and entry.state and entry.state.busy)


def test_router_restart_everyone_reconnects(fleet):
    site = fleet.tmp / "site.yaml"
    site.write_text(yaml.safe_dump(SITE))
    procs = [router := fleet.router(wait=False), planner := fleet.planner(site, wait=False),
             fleet.agents(robot("ro_dog1", "position#1", skills=["moveto(name, position#x)"]),
                          robot("ro_car1", "position#2", skills=["moveto(name, position#x)"]),
                          wait=False),
             fleet.agents(robot("ro_arm1", "position#3", skills=["pick(name)", "place(position#x)"]),
                          wait=False)]
    fleet.ready(*procs)
    reg = fleet.registry()
    assert reg.wait_for(lambda r: len(r) == 3, 20)
    router.stop()
    assert reg.wait_for(lambda r: len(r) == 0, 5)  # the registry follows the loss
    t0 = time.monotonic()
    fleet.router()
    assert reg.wait_for(lambda r: len(r) == 3, 15), reg.robots()
    print(f"\nregistry whole again {time.monotonic() - t0:.2f} s after the router restarted")
    assert wait_until(lambda: planner.log().count("ro_arm1 joined") == 2, 10), planner.log()
    print(f"planner's registry whole again {time.monotonic() - t0:.2f} s after the restart")
    client = FleetClient(fleet.session(), Keys(fleet.namespace))  # a mission across them all
    accepted = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_cup@position#2")]))
    assert wait_until(lambda: client.status(accepted.mission_id).state.finished, 30)
    status = client.status(accepted.mission_id)
    assert status.state == "succeeded", status


def test_agent_stops_cleanly_on_sigterm(fleet):
    fleet.router()
    proc = fleet.agents(robot("ro_dog1", "position#1"))
    reg = fleet.registry()
    assert reg.wait_for(lambda r: len(r) == 1, 20)
    assert proc.stop() == 0, proc.log()
    assert not reg.alive("ro_dog1")
    assert "ro_dog1 stopped" in proc.log()
