"""Missions that share a fleet, through the whole runtime (router, planner, agents: OS processes,
loopback only): reservations, waits instead of `busy` failures, a belief that follows the robots'
reports, and a hand-off whose steps overlap in the parallel mode. Kinematic robots with short
durations; goals are given structured so the planner needs no language model."""

from __future__ import annotations

import random

import pytest
from fleetproc import ROOT, Fleet, robot, wait_until

from fleet_bus.client import FleetClient
from fleet_cli.sitefiles import load_site
from fleet_planner.world import WorldState
from protocol import messages as M
from protocol.actions import parse_action
from protocol.codec import decode, encode
from protocol.keys import Keys

OFFICE = ROOT / "deploy" / "sites" / "office.yaml"
MOVE = ["moveto(name, position#x)"]
ARM_SKILLS = ["pick(name)", "place(position#x)", "wipe(name)"]


def office_robots(dog_s: float = 0.05, arm_s: float = 0.05, **arm_durations: float) -> list[dict]:
    """deploy/fleets/office.yaml's robots (ro_dog1, ro_arm1, ro_drone1), faster."""
    return [robot("ro_dog1", "position#1", kind="dog", skills=MOVE, workload=3000,
                  default_s=dog_s),
            robot("ro_arm1", "position#3", kind="arm", skills=ARM_SKILLS, default_s=arm_s,
                  durations=arm_durations),
            robot("ro_drone1", "position#2", kind="drone", skills=MOVE, workload=500,
                  default_s=dog_s)]


def start(fleet: Fleet, *planner_args: str, robots: list[dict] | None = None) -> FleetClient:
    procs = [fleet.router(wait=False),
             planner := fleet.planner(OFFICE, "--max-missions", "4", *planner_args, wait=False),
             fleet.agents(*(robots or office_robots()), wait=False)]
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_arm1", "ro_drone1")
    return FleetClient(fleet.session(), Keys(fleet.namespace), timeout_s=10.0)


def finished(client: FleetClient, ids: list[str], timeout: float) -> list[M.MissionStatus]:
    out: dict[str, M.MissionStatus] = {}

    def poll() -> bool:
        for mid in ids:
            if mid not in out and (s := client.status(mid, with_events=True)).state.finished:
                out[mid] = s
        return len(out) == len(ids)

    assert wait_until(poll, timeout, step=0.2), f"{len(out)}/{len(ids)} finished"
    return [out[mid] for mid in ids]


def submit(client: FleetClient, goal: str) -> str:
    return client.submit(M.MissionRequest(goals=[M.GoalSpec.parse(goal)])).mission_id


def events(status: M.MissionStatus, kind: type) -> list:
    return [e for e in status.events if isinstance(e.event, kind)]


def replayed(statuses: list[M.MissionStatus], cards) -> WorldState:
    """The world after every step that succeeded, in the order the robots finished them."""
    done = []
    for status in statuses:
        planned = {e.event.step: e.event.action for e in events(status, M.Planned)}
        done += [(e.stamp, planned[e.event.step], status.mission_id)
                 for e in events(status, M.Result) if e.event.result.ok]
    state = WorldState.build(load_site(OFFICE), cards)
    for i, (_, text, mission) in enumerate(sorted(done)):
        verdict, state = state.step(parse_action(text))
        assert verdict, f"{text} ({mission}): {verdict.message}; before: {sorted(done)[:i][-8:]}"
    return state


def belief(fleet: Fleet) -> M.BeliefSnapshot:
    [reply] = list(fleet.sessions[0].get(Keys(fleet.namespace).planner_belief(), timeout=5.0))
    return decode(reply.ok.payload.to_bytes(), M.BeliefSnapshot)


FEASIBLE = ["obj_cup@position#6", "wipe:obj_coffee", "obj_cup@position#3", "obj_cup@position#2",
            "obj_coffee@position#5", "obj_cup@user#1", "obj_coffee@position#4",
            "obj_cup@position#1", "obj_tissue@position#8"]
# Nothing here can lift from the cabinet (no arm stands on ws_cabinet): a true LoAError.
CABINET = ["obj_tissue@position#2", "obj_stapler@position#1"]


@pytest.mark.slow
def test_thirty_concurrent_missions_end_with_true_reasons_and_a_consistent_world(tmp_path):
    with Fleet(tmp_path) as fleet:
        client = start(fleet)
        registry = fleet.registry()
        assert registry.wait_for(lambda r: len(r) == 3, 10)
        cards = registry.cards()
        rng = random.Random(13)
        goals = [rng.choice(FEASIBLE) for _ in range(27)] + CABINET + ["obj_cup@position#6"]
        ids = [submit(client, goal) for goal in goals]
        statuses = finished(client, ids, 150)
        for goal, s in zip(goals, statuses, strict=True):
            assert "busy" not in s.reason, s.reason
            assert all(e.event.result.code != M.SkillErrorCode.BUSY for e in events(s, M.Result))
            if goal in CABINET:
                [signal] = events(s, M.Signalled)
                assert s.state == M.MissionState.IMPRACTICAL and "ws_cabinet" in \
                    signal.event.reason, (goal, s.reason)
            else:
                assert s.state == M.MissionState.SUCCEEDED, (goal, s.reason)
        assert any(events(s, M.Waiting) for s in statuses)  # they did contend
        world = replayed(statuses, cards)
        snapshot = {r.name: r for r in belief(fleet).robots}
        for name, entry in registry.robots().items():
            reported = entry.state
            assert reported is not None and not reported.busy
            assert (world.robots[name].position, world.robots[name].holding) == \
                (reported.position, reported.holding), name
            assert (snapshot[name].position, snapshot[name].holding) == \
                (reported.position, reported.holding), name


def test_a_mission_needing_a_held_arm_waits_for_it_then_succeeds(tmp_path):
    with Fleet(tmp_path) as fleet:
        client = start(fleet, robots=office_robots(wipe=4.0))  # the second plans meanwhile
        first = submit(client, "wipe:obj_coffee")
        assert wait_until(lambda: events(client.status(first, with_events=True), M.Dispatched), 30)
        second = submit(client, "obj_cup@position#6")
        waits: list[M.MissionStatus] = []
        assert wait_until(lambda: waits.append(client.status(second)) or
                          waits[-1].state != M.MissionState.QUEUED and
                          waits[-1].state != M.MissionState.RUNNING, 30)
        assert waits[-1].state == M.MissionState.WAITING, waits[-1]
        assert waits[-1].reason == f"waiting for ro_arm1 (mission {first})"
        one, two = finished(client, [first, second], 60)
        assert one.state == two.state == M.MissionState.SUCCEEDED, (one.reason, two.reason)
        # it may wait again after the first wait (its replanned step can find the arm still
        # held while the first mission settles, or busy ending its call): always for the arm
        wait, *later = events(two, M.Waiting)
        assert wait.event.holder == first and "ro_arm1" in wait.event.resources
        assert all(w.event.holder in (first, None) and w.event.resources == ["ro_arm1"]
                   for w in later), later
        end_of_first = max(e.stamp for e in events(one, M.Result))
        assert min(e.stamp for e in events(two, M.Dispatched)) >= end_of_first


def test_a_busy_robot_is_waited_for_and_its_reported_holding_is_believed(tmp_path):
    """A direct call (not the planner's) keeps the arm busy and leaves it holding the cup: the
    mission waits instead of failing, then plans from what the arm reports it holds."""
    with Fleet(tmp_path) as fleet:
        client = start(fleet, robots=office_robots(pick=1.5))
        [warm] = finished(client, [submit(client, "wipe:obj_coffee")], 60)  # planner loaded
        assert warm.state == M.MissionState.SUCCEEDED, warm.reason
        keys = Keys(fleet.namespace)
        registry = fleet.registry()
        assert registry.wait_for(lambda r: "ro_arm1" in r, 10)
        direct = M.ToolCall(call_id="direct-1", robot="ro_arm1", skill="pick", args=["obj_cup"])
        replies = fleet.session().get(keys.robot_skill("ro_arm1", "pick"),
                                      payload=encode(direct), timeout=10.0)
        assert wait_until(lambda: (e := registry.entry("ro_arm1")) and e.state and e.state.busy,
                          10, step=0.01)
        mission = submit(client, "obj_cup@position#6")
        assert decode(next(iter(replies)).ok.payload.to_bytes(), M.SkillResult).ok
        [status] = finished(client, [mission], 60)
        assert status.state == M.MissionState.SUCCEEDED, status.reason
        assert events(status, M.Waiting) and "busy" in events(status, M.Waiting)[0].event.reason
        assert all(e.event.result.ok for e in events(status, M.Result))
        assert status.executed == ["ro_arm1.place(position#6)"]  # it holds the cup already


def test_handoff_in_parallel_mode_overlaps_the_carriers_approach_with_the_arms_pick(tmp_path):
    with Fleet(tmp_path) as fleet:
        client = start(fleet, robots=office_robots(dog_s=0.8, arm_s=0.8))
        [status] = finished(client, [submit(client, "obj_cup@position#2")], 60)
        assert status.state == M.MissionState.SUCCEEDED, status.reason
        spans = _spans(status)
        moves = [s for s in spans if s[0].endswith(("dog1", "drone1")) and "none" in s[1]]
        picks = [s for s in spans if s[0] == "ro_arm1" and s[1].startswith("pick")]
        assert moves and picks, spans
        (_, _, m0, m1), (_, _, p0, p1) = moves[0], picks[0]
        assert m0 < p1 and p0 < m1, spans  # the two ran at the same time


def _spans(status: M.MissionStatus) -> list[tuple[str, str, float, float]]:
    """(robot, skill(args), dispatched, result) of each step."""
    start = {e.event.step: e for e in events(status, M.Dispatched)}
    out = []
    for e in events(status, M.Result):
        call = start[e.event.step].event.call
        out.append((call.robot, f"{call.skill}({', '.join(call.args)})",
                    start[e.event.step].stamp, e.stamp))
    return out
