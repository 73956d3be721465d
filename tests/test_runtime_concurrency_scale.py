"""1,000 robots over two meshed routers: every one visible to the planner, which still plans.

Router B connects to router A (a mesh); four agent processes host 250 robots each (each process
shares one zenoh session among its robots: a router here accepts a few hundred client sessions),
two on each router; the planner's session is on A, so half the fleet reaches it only across the
router-to-router link. Kinematic robots; the mission's goal is structured. Bounded: with the
agents' processes started the registry is complete in seconds (bench/bench_join.py)."""

from __future__ import annotations

import pytest
from fleetproc import ROOT, Fleet, free_port, robot, wait_until

from fleet_bus.client import FleetClient
from protocol import messages as M
from protocol.codec import decode
from protocol.keys import Keys

AGENTS, PROCS = 1000, 4
KINDS = ("dog", "car", "drone", "arm")
SKILLS = {"dog": ["moveto(name, position#x)"], "car": ["moveto(name, position#x)"],
          "drone": ["moveto(name, position#x)"], "arm": ["pick(name)", "place(position#x)"]}


def belief(session, keys: Keys) -> M.BeliefSnapshot | None:
    for reply in session.get(keys.planner_belief(), timeout=5.0):
        if reply.ok is not None:
            return decode(reply.ok.payload.to_bytes(), M.BeliefSnapshot)
    return None


@pytest.mark.slow
def test_a_thousand_agents_over_two_meshed_routers_are_all_visible_to_the_planner(tmp_path):
    with Fleet(tmp_path) as fleet:
        second = f"tcp/127.0.0.1:{free_port()}"
        fleet.router()
        fleet.spawn("router-b", "router", "--listen", second, "--connect", fleet.endpoint,
                    role="router").ready()
        planner = fleet.planner(ROOT / "deploy" / "sites" / "office.yaml")
        names = [f"ro_{KINDS[i % 4]}{i}" for i in range(AGENTS)]
        for p in range(PROCS):
            zenoh = {"connect": [(fleet.endpoint, second)[p % 2]]}
            group = [robot(n, f"position#{i % 8 + 1}", kind=n[3:].rstrip("0123456789"),
                           skills=SKILLS[n[3:].rstrip("0123456789")], default_s=0.01,
                           state_period_s=10.0, zenoh=zenoh)
                     for i, n in enumerate(names[p::PROCS])]
            fleet.agents(*group, wait=False, extra=("--shared-session",))
        session = fleet.session()
        keys = Keys(fleet.namespace)
        seen: list[int] = [0]

        def all_visible() -> bool:
            snapshot = belief(session, keys)
            seen[0] = len(snapshot.robots) if snapshot else 0
            return seen[0] == AGENTS

        assert wait_until(all_visible, 120, step=0.5), f"planner sees {seen[0]}/{AGENTS}"
        # ...and, with all of them registered, still answers and runs a mission through the
        # loop (a goal that holds already: the solver's cost is bench_makespan's business)
        client = FleetClient(session, keys, timeout_s=10.0)
        accepted = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_tissue@ws_cabinet")]))
        done: list[M.MissionStatus] = []
        assert wait_until(lambda: done.append(client.status(accepted.mission_id)) or
                          done[-1].state.finished, 60, step=0.2), planner.log()[-2000:]
        assert done[-1].state == M.MissionState.SUCCEEDED, done[-1].reason
        assert len(client.missions()) == 1
