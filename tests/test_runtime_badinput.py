"""Bad input to every queryable and subscriber of a running fleet: error replies or a logged
drop, never a dead process (router, planner, observer, agent as OS processes)."""

from __future__ import annotations

import os

import msgpack
import pytest
import yaml
from fleetproc import Fleet, robot, wait_until

from fleet_bus.client import FleetClient
from protocol import messages as M
from protocol.codec import VERSION, decode, encode
from protocol.keys import Keys

SITE = {"workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                       {"name": "ws_table", "positions": ["position#3"]}],
        "objects": [{"name": "obj_cup", "position": "position#3", "weight": 200}]}


def bad_payloads() -> dict[str, bytes]:
    call = M.ToolCall(call_id="x", robot="ro_dog1", skill="moveto", args=["none", "position#2"])
    body = call.model_dump(mode="json")
    return {
        "random bytes": os.urandom(256),
        "wrong version": msgpack.packb({"v": VERSION + 7, "t": "ToolCall", "d": body}),
        "wrong type": encode(M.RobotState(name="ro_dog1", position="position#1")),
        "wrong field types": msgpack.packb({"v": VERSION, "t": "ToolCall",
                                            "d": {**body, "args": 5, "timeout_s": "soon"}}),
        "not a map": msgpack.packb([1, 2, 3]),
        "oversize": msgpack.packb({"v": VERSION, "t": "ToolCall",
                                   "d": {**body, "call_id": "y" * (2 << 20)}}),
    }


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        yield f


def test_bad_payloads_everywhere_and_everyone_stays_up(fleet):
    site = fleet.tmp / "site.yaml"
    site.write_text(yaml.safe_dump(SITE))
    procs = [router := fleet.router(wait=False),
             observer := fleet.observer(fleet.tmp / "fleet.db", wait=False),
             planner := fleet.planner(site, wait=False),
             agents := fleet.agents(
                 robot("ro_dog1", "position#1", skills=["moveto(name, position#x)"]),
                 robot("ro_arm1", "position#3", skills=["pick(name)", "place(position#x)"]),
                 wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_arm1")
    session = fleet.session()
    keys = Keys(fleet.namespace)
    client = FleetClient(session, keys)
    accepted = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_cup@position#3")]))
    queryables = {  # key -> does it read the payload?
        keys.robot_skill("ro_dog1", "moveto"): True, keys.robot_cancel("ro_dog1"): True,
        keys.robot_card("ro_dog1"): False, keys.mission_submit(): True,
        keys.mission_status(accepted.mission_id): True, keys.any_mission_status(): True,
        keys.mission_cancel(accepted.mission_id): True, keys.site(): False,
    }
    for what, payload in bad_payloads().items():
        for key, reads in queryables.items():
            replies = list(session.get(key, payload=payload, timeout=5))
            assert replies, f"{what} on {key}: no reply at all"
            if reads:
                errors = [decode(r.err.payload.to_bytes(), M.ErrorReply) for r in replies
                          if r.err is not None]
                assert errors and errors[0].code == "decode_error", (what, key, replies)
        for key in (keys.robot_state("ro_dog1"), keys.robot_card("ro_arm1"),
                    keys.mission_event(accepted.mission_id), f"{fleet.namespace}/robot/x/state"):
            session.put(key, payload)
    with session.liveliness().declare_token(f"{fleet.namespace}/robot/NOT_A_ROBOT/alive"):
        pass
    for proc in (router, observer, planner, agents):
        assert proc.alive(), proc.log()
    assert wait_until(lambda: "bad event" in observer.log(), 5), observer.log()
    assert "bad state from ro_dog1 dropped" in planner.log()
    assert "bad moveto call dropped" in agents.log()
    # "wrong type" is a well-formed state for ro_dog1 from a session that is not the robot's:
    # the planner's registry holds the dog as conflicted until the robot alone speaks for it.
    # (A state older than the robot's last one is dropped before that check: no conflict then.)
    assert wait_until(lambda: "ro_dog1 conflicted" not in planner.log()
                      or "ro_dog1 usable again" in planner.log(), 30), planner.log()
    # and the fleet still works
    status = client.status(accepted.mission_id)
    assert wait_until(lambda: client.status(accepted.mission_id).state.finished, 30), status
    after = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_cup@position#2")]))
    assert wait_until(lambda: client.status(after.mission_id).state.finished, 60)
    assert client.status(after.mission_id).state == "succeeded", client.status(after.mission_id)
