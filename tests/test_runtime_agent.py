"""The agent runtime and the registry on real zenoh sessions (a router in this process, loopback)."""

from __future__ import annotations

import threading

import pytest
from fleetproc import free_port, wait_until

from fleet_bus.registry import BAD_INPUT, Change, FleetRegistry
from fleet_bus.zenoh_config import (
    ZenohConfigError,
    ZenohSettings,
    build_config,
    open_session,
    settings_from,
)
from protocol.codec import decode, encode
from protocol.keys import Keys
from protocol.messages import (
    Ack,
    Cancel,
    ErrorReply,
    RobotState,
    SkillErrorCode,
    SkillResult,
    ToolCall,
)
from protocol.site import RobotCard
from robot_agent.config import AgentConfigError, load_agent_config, parse_agent_config
from robot_agent.driver import SkillOutcome
from robot_agent.drivers import DriverError, build_driver
from robot_agent.drivers.kinematic import KinematicDriver
from robot_agent.runtime import Agent

NS = "t/agent"
KEYS = Keys(NS)
ARM = {"name": "ro_arm1", "workload": 500, "position": "position#1",
       "skills": ["moveto(name, position#x)", "pick(name)", "place(position#x)", "wipe(name)"],
       "driver": {"type": "kinematic", "default_s": 0.05, "durations": {"wipe": 0.6}},
       "namespace": NS, "state_period_s": 0.2}


@pytest.fixture(scope="module")
def endpoint():
    ep = f"tcp/127.0.0.1:{free_port()}"
    with open_session(settings_from({"mode": "router", "listen": [ep]}, env={})):
        yield ep


@pytest.fixture
def bus(endpoint):
    """Two client sessions: one for the agent, one for the test (the planner's side)."""
    settings = settings_from({"connect": [endpoint], "connect_timeout_s": 5}, env={})
    with open_session(settings) as robot_side, open_session(settings) as planner_side:
        yield robot_side, planner_side


@pytest.fixture
def arm(bus):
    config = parse_agent_config(ARM)
    agent = Agent(bus[0], config.card(), build_driver("kinematic", config.driver.options),
                  namespace=NS, state_period_s=0.2, stop_grace_s=0.1)
    with agent:
        yield agent


def call(session, skill, *args, call_id="c1", robot="ro_arm1", timeout_s=5.0):
    msg = ToolCall(call_id=call_id, robot=robot, skill=skill, args=list(args), timeout_s=timeout_s)
    return get(session, KEYS.robot_skill("ro_arm1", skill), encode(msg))


def get(session, key, payload, timeout=5.0):
    out = []
    for rep in session.get(key, payload=payload, timeout=timeout):
        if rep.ok is not None:
            out.append(decode(rep.ok.payload.to_bytes(), (SkillResult, Ack, RobotCard)))
        else:
            out.append(decode(rep.err.payload.to_bytes(), ErrorReply))
    return out


def test_card_and_skill_change_state(arm, bus):
    _, planner = bus
    [card] = get(planner, KEYS.robot_card("ro_arm1"), None)
    assert card.name == "ro_arm1" and "wipe" in card.skill_names
    [result] = call(planner, "moveto", "none", "position#4")
    assert result.ok and result.end_state.position == "position#4"
    [card] = get(planner, KEYS.robot_card("ro_arm1"), None)
    assert card.position == "position#4"  # the card says where the robot is now
    [result] = call(planner, "place", "position#4", call_id="c2")
    assert not result.ok and result.code == "precondition"


def test_one_skill_at_a_time_and_cancel(arm, bus):
    _, planner = bus
    first: list = []
    worker = threading.Thread(target=lambda: first.extend(call(planner, "wipe", "obj_x")))
    worker.start()
    assert wait_until(lambda: arm.busy, 3)
    [busy] = call(planner, "pick", "obj_y", call_id="c2")
    assert isinstance(busy, ErrorReply) and busy.code == "busy" and "c1" in busy.message
    [nope] = get(planner, KEYS.robot_cancel("ro_arm1"), encode(Cancel(call_id="other")))
    assert not nope.ok
    [ack] = get(planner, KEYS.robot_cancel("ro_arm1"), encode(Cancel(reason="test")))
    assert ack.ok
    worker.join(5)
    assert first[0].code == "cancelled" and "test" in first[0].message
    [result] = call(planner, "pick", "obj_y", call_id="c3")
    assert result.ok and result.end_state.holding == "obj_y"


def test_calls_that_cannot_be_for_this_robot_are_refused(arm, bus):
    _, planner = bus
    cases = {
        "d.args": call(planner, "pick", call_id="a"),
        "d.args.0": call(planner, "pick", "position#2", call_id="b"),
        "d.args.1": call(planner, "moveto", "none", "obj_cup", call_id="c"),
        "d.robot": call(planner, "pick", "obj_a", robot="ro_other", call_id="d"),
    }
    for field, [reply] in cases.items():
        assert isinstance(reply, ErrorReply) and reply.code == "bad_request", field
        assert reply.field == field, reply
    [garbage] = get(planner, KEYS.robot_skill("ro_arm1", "pick"), b"\x93\x01\x02")
    assert garbage.code == "decode_error"
    [empty] = get(planner, KEYS.robot_cancel("ro_arm1"), None)
    assert empty.code == "decode_error"
    [ok] = call(planner, "pick", "obj_a", call_id="e")
    assert ok.ok  # still serving


def test_state_is_published_periodically_and_on_change(arm, bus):
    _, planner = bus
    states: list[RobotState] = []
    with planner.declare_subscriber(KEYS.robot_state("ro_arm1"),
                                    lambda s: states.append(decode(s.payload.to_bytes(),
                                                                   RobotState))):
        assert wait_until(lambda: len(states) >= 2, 3)  # periodic
        call(planner, "wipe", "obj_x", call_id="w")
        assert wait_until(lambda: any(s.busy and s.call_id == "w" for s in states), 2)
        assert wait_until(lambda: not states[-1].busy, 2)
    seqs = [s.seq for s in states]
    assert seqs == sorted(seqs)


def test_registry_sees_join_state_and_leave(bus, endpoint):
    robot_side, planner = bus
    events = []
    with FleetRegistry(planner, KEYS) as reg:
        reg.add_listener(events.append)
        config = parse_agent_config({**ARM, "name": "ro_dog1", "skills": ["moveto(name, position#x)"]})
        agent = Agent(robot_side, config.card(), KinematicDriver(), namespace=NS,
                      state_period_s=0.1).start()
        assert reg.wait_for(lambda r: "ro_dog1" in r, 5)
        get(planner, KEYS.robot_skill("ro_dog1", "moveto"),
            encode(ToolCall(call_id="m", robot="ro_dog1", skill="moveto",
                            args=["none", "position#9"])))
        assert wait_until(lambda: reg.card("ro_dog1").position == "position#9", 3)
        lost = threading.Event()
        reg.watch("ro_dog1", lambda name: lost.set())
        agent.stop()
        assert lost.wait(3) and not reg.alive("ro_dog1")
    changes = [e.change for e in events if e.robot == "ro_dog1"]
    assert changes[0] == Change.JOINED and changes[-1] == Change.LEFT
    # a watch on a robot that is gone fires at once
    fired = []
    with FleetRegistry(planner, KEYS) as reg:
        reg.watch("ro_dog1", fired.append)
    assert fired == ["ro_dog1"]


def test_registry_sees_robots_already_up_and_ignores_garbage(arm, bus):
    _, planner = bus
    with FleetRegistry(planner, KEYS) as reg:
        assert reg.wait_for(lambda r: "ro_arm1" in r, 5)  # liveliness history
        planner.put(KEYS.robot_state("ro_arm1"), b"\x00garbage")
        planner.put(KEYS.robot_card("ro_arm1"), encode(RobotCard(
            name="ro_fake", skills=["pick(name)"], workload=1, position="position#1")))
        planner.put(f"{NS}/robot/notarobot/state", b"x")
        bad = f"alive:{NS}/robot/BAD/alive"  # counted once the registry has turned it away
        seen = BAD_INPUT.by_source.get(bad, 0)
        with planner.liveliness().declare_token(f"{NS}/robot/BAD/alive"):
            assert wait_until(lambda: BAD_INPUT.by_source.get(bad, 0) > seen, 5)
        assert list(reg.robots()) == ["ro_arm1"]
        assert reg.card("ro_arm1").name == "ro_arm1"


def test_stop_finishes_a_short_skill_then_withdraws(bus):
    robot_side, planner = bus
    config = parse_agent_config({**ARM, "name": "ro_arm2",
                                 "driver": {"type": "kinematic", "default_s": 0.3}})
    agent = Agent(robot_side, config.card(), build_driver("kinematic", config.driver.options),
                  namespace=NS, stop_grace_s=2.0).start()
    results: list = []
    worker = threading.Thread(target=lambda: results.extend(get(
        planner, Keys(NS).robot_skill("ro_arm2", "pick"),
        encode(ToolCall(call_id="p", robot="ro_arm2", skill="pick", args=["obj_a"])))))
    worker.start()
    assert wait_until(lambda: agent.busy, 3)
    agent.stop()
    worker.join(5)
    assert results and results[0].ok  # finished within the grace period, then left
    replies = list(planner.get(KEYS.robot_card("ro_arm2"), timeout=1))
    assert replies == []


def test_kinematic_driver_rules():
    driver = KinematicDriver(durations={"moveto": 0.0}, default_s=0.0, fail={"wipe": "grasp_failed"})
    driver.open(RobotCard(name="ro_a", skills=["pick(name)"], workload=1, position="position#2"))
    never = threading.Event()
    assert driver.state().position == "position#2"
    assert driver.execute("pick", ["obj_a"], never, 1.0).ok
    assert driver.execute("pick", ["obj_b"], never, 1.0).code == "precondition"
    assert driver.execute("wipe", ["obj_a"], never, 1.0) == SkillOutcome.failure(
        "grasp_failed", "wipe failed (configured)")
    assert driver.execute("moveto", ["obj_a", "position#5"], never, 1.0).ok
    assert (driver.state().position, driver.state().holding) == ("position#5", "obj_a")
    slow = KinematicDriver(default_s=5.0)
    assert slow.execute("wipe", ["obj_a"], never, 0.05).code == "timeout"
    with pytest.raises(ValueError, match="durations.moveto"):
        KinematicDriver(durations={"moveto": -1})
    with pytest.raises(DriverError, match="unknown driver"):
        build_driver("warp")
    with pytest.raises(DriverError, match="default_s"):
        build_driver("kinematic", {"default_s": "fast"})


def test_robot_file_errors_name_the_field(tmp_path):
    with pytest.raises(AgentConfigError, match="workload"):
        parse_agent_config({**ARM, "workload": -5})
    with pytest.raises(AgentConfigError, match="skills"):
        parse_agent_config({**ARM, "skills": ["pick(("]})
    with pytest.raises(AgentConfigError, match="colour"):
        parse_agent_config({**ARM, "colour": "red"})
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed")
    with pytest.raises(AgentConfigError, match="not valid YAML"):
        load_agent_config(bad)
    with pytest.raises(AgentConfigError, match="cannot read"):
        load_agent_config(tmp_path / "missing.yaml")
    assert parse_agent_config({**ARM, "driver": "kinematic"}).driver.type == "kinematic"
    assert parse_agent_config(ARM).card().kind == "arm"


def test_zenoh_settings_precedence_and_errors(tmp_path):
    env = {"FLEET_ZENOH_CONNECT": "tcp/10.0.0.1:7447", "FLEET_ZENOH_LEASE_S": "5"}
    s = settings_from({"connect": ["tcp/127.0.0.1:1"]}, {"connect": "tcp/h:2", "mode": "peer"},
                      env=env)
    assert (s.connect, s.mode, s.lease_s) == (("tcp/127.0.0.1:1",), "peer", 5.0)
    assert ZenohSettings().endpoints == ("tcp/127.0.0.1:7447",)
    assert not ZenohSettings().multicast_scouting
    conf = build_config(ZenohSettings(lease_s=1.5))
    assert conf.get_json("scouting/multicast/enabled") == "false"
    assert conf.get_json("transport/link/tx/lease") == "1500"
    for bad in ({"mode": "boss"}, {"connect": "localhost"}, {"lease_s": "soon"},
                {"lease_s": 0}, {"colour": 1}, {"config_file": str(tmp_path / "nope.json5")}):
        with pytest.raises(ZenohConfigError):
            settings_from(bad, env={})


class Overrunning(KinematicDriver):
    """A driver that ignores its timeout and stops only when cancelled, as a buggy one might."""

    def execute(self, skill, args, cancel, timeout_s):
        cancel.wait(30)
        return SkillOutcome.failure(SkillErrorCode.CANCELLED, f"{skill} stopped")


def test_the_watchdog_times_out_a_driver_that_overruns(bus):
    robot_side, planner = bus
    config = parse_agent_config(ARM)
    # a 30 s state period: the answer comes within the query's 5 s only if the watchdog (the
    # state thread) wakes at the call's deadline
    with Agent(robot_side, config.card(), Overrunning(), namespace=NS, state_period_s=30.0):
        [result] = call(planner, "wipe", "obj_a", timeout_s=0.3)
    assert result.code == SkillErrorCode.TIMEOUT and "ran past 0.3 s" in result.message
