"""Separate machines: router and agents in their own network namespaces, joined by veth links.

    root ns (this test: registry, skill calls) --veth-- router ns --veth-- agent ns

Needs root and `ip netns`; skipped with the reason otherwise. Also checks the lease: with the
agent's link cut (not its process killed), the router drops it after the lease and the registry
sees it gone within lease + 1 s.
"""

from __future__ import annotations

import os
import random
import shutil
import subprocess
import threading
import time
import uuid

import pytest
from fleetproc import Fleet, robot

from fleet_bus.zenoh_config import DEFAULT_LEASE_S
from protocol.codec import decode, encode
from protocol.keys import Keys
from protocol.messages import SkillResult, ToolCall


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=10)


def _netns_unavailable() -> str | None:
    if os.geteuid() != 0:
        return "needs root to create network namespaces (ip netns)"
    if shutil.which("ip") is None:
        return "the `ip` command (iproute2) is not installed"
    probe = f"flt-probe-{uuid.uuid4().hex[:6]}"
    try:
        _ip("netns", "add", probe)
        _ip("netns", "del", probe)
    except (subprocess.CalledProcessError, OSError) as exc:
        return f"cannot create network namespaces here: {exc}"
    return None


class Topology:
    """Two namespaces and two veth pairs on random private /30 subnets."""

    def __init__(self) -> None:
        tag = uuid.uuid4().hex[:6]
        self.router_ns, self.agent_ns = f"flt-r-{tag}", f"flt-a-{tag}"
        a, b = random.randint(0, 255), random.randint(0, 63) * 4
        self.root_ip, self.router_ip_root = f"10.201.{a}.{b + 1}", f"10.201.{a}.{b + 2}"
        self.router_ip_agent, self.agent_ip = f"10.202.{a}.{b + 1}", f"10.202.{a}.{b + 2}"
        self.links = (f"vr{tag}", f"vR{tag}", f"va{tag}", f"vA{tag}")

    def up(self) -> None:
        root_end, router_end1, router_end2, agent_end = self.links
        for ns in (self.router_ns, self.agent_ns):
            _ip("netns", "add", ns)
            _ip("-n", ns, "link", "set", "lo", "up")
        _ip("link", "add", root_end, "type", "veth", "peer", "name", router_end1)
        _ip("link", "set", router_end1, "netns", self.router_ns)
        _ip("addr", "add", f"{self.root_ip}/30", "dev", root_end)
        _ip("link", "set", root_end, "up")
        _ip("-n", self.router_ns, "addr", "add", f"{self.router_ip_root}/30", "dev", router_end1)
        _ip("-n", self.router_ns, "link", "set", router_end1, "up")
        _ip("-n", self.router_ns, "link", "add", router_end2, "type", "veth", "peer", "name",
            agent_end, "netns", self.agent_ns)
        _ip("-n", self.router_ns, "addr", "add", f"{self.router_ip_agent}/30", "dev", router_end2)
        _ip("-n", self.router_ns, "link", "set", router_end2, "up")
        _ip("-n", self.agent_ns, "addr", "add", f"{self.agent_ip}/30", "dev", agent_end)
        _ip("-n", self.agent_ns, "link", "set", agent_end, "up")

    def cut_agent_link(self) -> None:
        _ip("-n", self.agent_ns, "link", "set", self.links[3], "down")

    def down(self) -> None:
        for ns in (self.agent_ns, self.router_ns):  # deleting a namespace deletes its veths
            subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=10)
        subprocess.run(["ip", "link", "del", self.links[0]], capture_output=True, timeout=10)


@pytest.fixture
def topo():
    reason = _netns_unavailable()
    if reason:
        pytest.skip(reason)
    t = Topology()
    try:
        t.up()
        yield t
    finally:
        t.down()


def test_router_and_agents_on_separate_network_namespaces(topo, tmp_path):
    with Fleet(tmp_path) as fleet:
        router = fleet.spawn("router", "router", "--listen", f"tcp/0.0.0.0:{fleet.port}",
                             prefix=("ip", "netns", "exec", topo.router_ns))
        assert router.wait_log("listening on"), router.log()
        fleet_endpoint = f"tcp/{topo.router_ip_root}:{fleet.port}"
        agent_endpoint = f"tcp/{topo.router_ip_agent}:{fleet.port}"
        files = [fleet.robot_file(robot(name, pos, durations={"moveto": 30.0}))
                 for name, pos in (("ro_dog1", "position#1"), ("ro_arm1", "position#2"))]
        agents = fleet.spawn("agents", "agent", *sum((["--config", str(f)] for f in files), []),
                             "--connect", agent_endpoint,
                             prefix=("ip", "netns", "exec", topo.agent_ns))
        assert agents.wait_log("agent(s) running"), agents.log()

        from fleet_bus.registry import FleetRegistry
        from fleet_bus.zenoh_config import open_session, settings_from

        session = open_session(settings_from({"connect": [fleet_endpoint],
                                              "connect_timeout_s": 10}, env={}))
        fleet.sessions.append(session)
        keys = Keys(fleet.namespace)
        with FleetRegistry(session, keys) as reg:
            assert reg.wait_for(lambda r: len(r) == 2, 15), agents.log()
            call = ToolCall(call_id="x", robot="ro_arm1", skill="pick", args=["obj_a"])
            [rep] = list(session.get(keys.robot_skill("ro_arm1", "pick"), payload=encode(call),
                                     timeout=5))
            assert decode(rep.ok.payload.to_bytes(), SkillResult).ok
            # the link goes dark during a skill: no socket is closed, only the lease can tell
            long = ToolCall(call_id="y", robot="ro_dog1", skill="moveto",
                            args=["none", "position#3"])
            threading.Thread(target=lambda: list(session.get(
                keys.robot_skill("ro_dog1", "moveto"), payload=encode(long), timeout=40)),
                daemon=True).start()
            assert reg.wait_for(lambda r: (s := r["ro_dog1"].state) is not None and s.busy, 5)
            lost = threading.Event()
            reg.watch("ro_dog1", lambda _n: lost.set())
            t0 = time.monotonic()
            topo.cut_agent_link()
            assert lost.wait(DEFAULT_LEASE_S + 1.0), "robot not dropped within lease + 1 s"
            print(f"\nlink cut: robot dropped after {time.monotonic() - t0:.2f} s "
                  f"(lease {DEFAULT_LEASE_S} s)")
