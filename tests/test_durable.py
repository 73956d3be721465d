"""The planner's store (fleet_planner.durable) on a real SQLite file, and what a restart needs
from it (fleet_planner.continuity): no bus here."""

from __future__ import annotations

import sqlite3

from fleet_planner.continuity import in_flight, next_step
from fleet_planner.durable import PlannerStore, belief_snapshot, restored_world
from fleet_planner.world import WorldState
from protocol import messages as M
from protocol.actions import parse_action
from protocol.site import RobotCard, Site

SITE = Site.model_validate({"name": "s", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2"]},
    {"name": "ws_table", "positions": ["position#3"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 100}]})
ARM = RobotCard(name="ro_arm1", kind="arm", skills=["pick(name)", "place(position#x)"],
                workload=1000, position="position#3")


def _events(mission_id: str) -> list[M.MissionEvent]:
    call = M.ToolCall(call_id=f"{mission_id}-0", mission_id=mission_id, robot="ro_arm1",
                      skill="pick", args=["obj_cup"])
    bodies = [M.Planned(step=0, action="ro_arm1.pick(obj_cup)"), M.Dispatched(step=0, call=call)]
    return [M.MissionEvent(mission_id=mission_id, seq=i, event=b) for i, b in enumerate(bodies)]


def test_missions_events_and_belief_survive_reopening_the_file(tmp_path):
    path = tmp_path / "planner.db"
    store = PlannerStore(path)
    request = M.MissionRequest(goals=[M.GoalSpec.parse("obj_cup@position#1")], max_steps=7)
    store.add_mission("m1", request, created=1.0)
    for event in _events("m1") + _events("m1"):  # the second copy is stored once
        store.add_event(event)
    store.add_event(M.MissionEvent(mission_id="m2", seq=0, event=M.Ended(
        state=M.MissionState.SUCCEEDED, reason="endPlanning")))
    state = WorldState.build(SITE, [ARM]).apply(parse_action("ro_arm1.pick(obj_cup)"))
    store.save_belief(belief_snapshot(state, version=3))
    store.close()
    assert sqlite3.connect(path).execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    again = PlannerStore(path)
    missions = {m.mission_id: m for m in again.missions()}
    assert missions["m1"].request == request and len(missions["m1"].events) == 2
    assert missions["m1"].state == M.MissionState.RUNNING
    assert missions["m2"].state == M.MissionState.SUCCEEDED and again.known("m1")
    restored = restored_world(WorldState.build(SITE, []), again.belief())
    assert restored.objects["obj_cup"].held_by == "ro_arm1"
    assert restored.objects["obj_cup"].position is None


def test_a_restart_finds_the_call_in_flight_and_numbers_on():
    events = _events("m1")
    step, call, action = in_flight(events)
    assert (step, call.call_id, action) == (0, "m1-0", "ro_arm1.pick(obj_cup)")
    assert next_step(events) == 1
    done = events + [M.MissionEvent(mission_id="m1", seq=2, event=M.Result(
        step=0, result=M.SkillResult(call_id="m1-0", ok=True)))]
    assert in_flight(done) is None


def test_a_belief_naming_a_position_the_site_no_longer_has_keeps_the_sites_placement():
    snapshot = M.BeliefSnapshot(objects=[M.PlacedObject(name="obj_cup", position="position#9")])
    restored = restored_world(WorldState.build(SITE, []), snapshot)
    assert restored.objects["obj_cup"].position == "position#3"
