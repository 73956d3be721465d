"""Lost links, with real processes (issue 14): a 10 s link cut to an agent in another network
namespace in the middle of a skill (the mission waits, learns the real outcome and succeeds;
with the agent's `stop` policy the skill is stopped and the mission replans), and a router
restart during a mission (loopback). Each prints its time to detect and to recover (pytest -s).

The netns tests need root and `ip netns` (skipped with the reason otherwise), as in
test_runtime_netns.py, whose topology they reuse.
"""

from __future__ import annotations

import time

import pytest
from faultkit import POLISH_VASE, arm, dog, final_status, next_event, report, site_file
from fleetproc import Fleet
from test_runtime_netns import Topology, _ip, _netns_unavailable

from fleet_bus.client import FleetClient
from protocol import messages as M
from protocol.keys import Keys

CUT_S = 10.0
GRACE_S = 15.0  # longer than the cut: the planner must wait for the robot, not replan


class CuttableTopology(Topology):
    def restore_agent_link(self) -> None:
        _ip("-n", self.agent_ns, "link", "set", self.links[3], "up")


@pytest.fixture
def fleet(tmp_path):  # tests ask for `topo` first: the processes stop before their namespaces go
    with Fleet(tmp_path) as f:
        yield f


@pytest.fixture
def topo():
    reason = _netns_unavailable()
    if reason:
        pytest.skip(reason)
    t = CuttableTopology()
    try:
        t.up()
        yield t
    finally:
        t.down()


def _netns_fleet(fleet: Fleet, topo: CuttableTopology, robot_spec: dict):
    """Router in its namespace, the arm's agent in another, planner and test in the root one."""
    router = fleet.spawn("router", "router", "--listen", f"tcp/0.0.0.0:{fleet.port}",
                         prefix=("ip", "netns", "exec", topo.router_ns))
    assert router.wait_log("listening on"), router.log()
    root_endpoint = f"tcp/{topo.router_ip_root}:{fleet.port}"
    agent = fleet.spawn("agent", "agent", "--config", str(fleet.robot_file(robot_spec)),
                        "--connect", f"tcp/{topo.router_ip_agent}:{fleet.port}",
                        prefix=("ip", "netns", "exec", topo.agent_ns))
    assert agent.wait_log("agent(s) running"), agent.log()
    planner = fleet.spawn("planner", "planner", "--site", str(site_file(fleet)), "--connect",
                          root_endpoint, "--namespace", fleet.namespace, "--no-warm-up",
                          "--link-grace-s", str(GRACE_S))
    assert planner.wait_log("planner ready"), planner.log()
    fleet.joined(planner, "ro_arm1")
    from fleet_bus.zenoh_config import open_session, settings_from

    session = open_session(settings_from({"connect": [root_endpoint], "connect_timeout_s": 10},
                                         env={}))
    fleet.sessions.append(session)
    return agent, planner, FleetClient(session, Keys(fleet.namespace))


def _cut_during_polish(fleet, topo, spec) -> tuple[M.MissionStatus, float, float, object]:
    agent, planner, client = _netns_fleet(fleet, topo, spec)
    with client.events() as feed:
        mission = client.submit(M.MissionRequest(goals=POLISH_VASE)).mission_id
        next_event(feed, mission, "dispatched", 90)  # planning is slow on a loaded machine
        time.sleep(1.0)  # in the middle of the skill
        t0 = time.monotonic()
        topo.cut_agent_link()
        assert planner.wait_log("lost ro_arm1", CUT_S), planner.log()
        detected = time.monotonic() - t0
        time.sleep(max(0.0, CUT_S - detected))
        topo.restore_agent_link()
        status = final_status(client, mission, 60)
    return status, detected, time.monotonic() - t0, agent


@pytest.mark.slow
def test_link_cut_mid_skill_the_mission_waits_learns_the_outcome_and_succeeds(topo, fleet):
    spec = arm(durations={"polish": 12.0})  # polish is not motion: the default is to finish
    status, detected, recovered, agent = _cut_during_polish(fleet, topo, spec)
    assert status.state == M.MissionState.SUCCEEDED, status
    results = [e.event.result for e in status.events if e.event.type == "result"]
    assert results[0].ok and "link lost" in results[0].message, results  # the real outcome
    assert len(results) == 1, results  # nothing was done twice
    assert "link to the router lost" in agent.log() and "back after" in agent.log()
    report("10 s link cut mid-skill (finish)", detected, recovered, status.state.value)


@pytest.mark.slow
def test_link_cut_with_the_stop_policy_stops_the_skill_and_the_mission_replans(topo, fleet):
    spec = arm(durations={"polish": 12.0}, on_disconnect="stop")
    status, detected, recovered, agent = _cut_during_polish(fleet, topo, spec)
    results = [e.event.result for e in status.events if e.event.type == "result"]
    assert not results[0].ok and results[0].code == M.SkillErrorCode.CANCELLED, results
    assert "on_disconnect: stop" in results[0].message
    assert status.state == M.MissionState.SUCCEEDED and results[-1].ok, status  # replanned
    assert "stop call" in agent.log()
    report("10 s link cut mid-skill (stop)", detected, recovered, status.state.value)


@pytest.mark.slow
def test_router_restart_during_a_mission_the_mission_succeeds(tmp_path):
    with Fleet(tmp_path) as fleet:
        router = fleet.router()
        procs = [fleet.agents(dog(durations={"moveto": 3.0}), wait=False),
                 fleet.agents(arm(), wait=False)]
        fleet.ready(*procs)
        planner = fleet.planner(site_file(fleet))
        fleet.joined(planner, "ro_dog1", "ro_arm1")
        client = FleetClient(fleet.session(), Keys(fleet.namespace))
        with client.events() as feed:
            mission = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse(
                "obj_cup@position#2")])).mission_id
            next_event(feed, mission, "dispatched", 30)
            t0 = time.monotonic()
            router.popen.kill()
            router.popen.wait(5)
            time.sleep(2.0)  # a 2 s outage
            fleet.router()
            assert planner.wait_log("lost ro_", 30), planner.log()
            detected = time.monotonic() - t0
            assert planner.wait_log("back after", 30), planner.log()
            status = final_status(client, mission, 90)
        assert status.state == M.MissionState.SUCCEEDED, status
        report("router restart (2 s)", detected, time.monotonic() - t0, status.state.value)


@pytest.mark.slow
def test_a_robot_that_stays_away_ends_the_mission_robot_lost_not_impractical(tmp_path):
    with Fleet(tmp_path) as fleet:
        procs = [fleet.router(wait=False),
                 victim := fleet.agents(arm(durations={"polish": 30.0}), wait=False)]
        fleet.ready(*procs)
        planner = fleet.planner(site_file(fleet), "--link-grace-s", "2")
        fleet.joined(planner, "ro_arm1")
        client = FleetClient(fleet.session(), Keys(fleet.namespace))
        with client.events() as feed:
            mission = client.submit(M.MissionRequest(goals=POLISH_VASE)).mission_id
            next_event(feed, mission, "dispatched", 30)
            t0 = time.monotonic()
            victim.kill()  # the only arm: without it the task looks impossible
            lost = next_event(feed, mission, "result", 30)
            detected = time.monotonic() - t0
            status = final_status(client, mission, 60)
        assert lost.event.result.code == M.SkillErrorCode.ROBOT_LOST, lost
        assert status.state == M.MissionState.ROBOT_LOST and "ro_arm1" in status.reason, status
        report("robot killed, never back (grace 2 s)", detected, None, status.state.value)
