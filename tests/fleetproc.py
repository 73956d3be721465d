"""Integration helpers: real OS processes of `fleet ...`, loopback only, torn down always.

A `Fleet` is one test's world: a router endpoint on a free port, a unique namespace, robot files
in the test's tmp dir, child processes with their logs, and client sessions for the test itself.
Multicast scouting is off everywhere (the default of fleet_bus.zenoh_config).

Readiness is read from the bus, as `fleet up` reads it: a planner is ready when its
`NS/planner/ready/*` token is up (it can plan), an observer its `NS/observer/ready/*`, an agent
process when each of its robots' liveliness tokens is; the router (no namespace) by its line.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
BASE_SKILLS = ["moveto(name, position#x)", "pick(name)", "place(position#x)"]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(predicate: Callable[[], Any], timeout: float, step: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return bool(predicate())


def child_env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("FLEET_", "ZENOH_"))}
    env.update(PYTHONUNBUFFERED="1", FLEET_LOG="INFO", PYTHONPATH=str(ROOT), **extra)
    return env


def robot(name: str, position: str, *, skills: list[str] | None = None, workload: int = 1000,
          kind: str | None = None, durations: dict[str, float] | None = None,
          default_s: float = 0.05, **extra: Any) -> dict[str, Any]:
    """A robot file's content (namespace and zenoh are filled in by Fleet)."""
    spec: dict[str, Any] = {"name": name, "position": position, "workload": workload,
                            "skills": skills or BASE_SKILLS,
                            "driver": {"type": "kinematic", "default_s": default_s,
                                       "durations": durations or {}},
                            "state_period_s": 0.5, **extra}
    if kind:
        spec["kind"] = kind
    return spec


READY = {"router": "listening on", "agent": "agent(s) running", "planner": "planner ready",
         "observer": "observer ready"}


@dataclass
class Proc:
    name: str
    popen: subprocess.Popen
    log_path: Path
    ready_text: str = ""
    ready_check: Callable[[], bool] | None = None  # its readiness token(s) on the bus

    def ready(self, timeout: float = 45.0) -> Proc:
        """Wait for the process's readiness token (else its ready line); fail the test with
        its log if it never comes."""
        if self.ready_check is None:
            assert self.wait_log(self.ready_text, timeout), f"{self.name} not ready:\n{self.log()}"
            return self
        ok = wait_until(lambda: not self.alive() or self.ready_check(), timeout, step=0.2)
        assert ok and self.alive(), f"{self.name} not ready:\n{self.log()}"
        return self

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def wait_log(self, text: str, timeout: float = 45.0) -> bool:
        return wait_until(lambda: text in self.log() or not self.alive(), timeout) and \
            text in self.log()

    def alive(self) -> bool:
        return self.popen.poll() is None

    def stop(self, timeout: float = 8.0) -> int | None:
        if self.alive():
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.kill()
        return self.popen.returncode

    def kill(self) -> None:
        if self.alive():
            self.popen.kill()
            self.popen.wait(5)


@dataclass
class Fleet:
    tmp: Path
    namespace: str = field(default_factory=lambda: f"test/{uuid.uuid4().hex[:10]}")
    port: int = field(default_factory=free_port)
    procs: list[Proc] = field(default_factory=list)
    sessions: list[Any] = field(default_factory=list)
    closers: list[Callable[[], None]] = field(default_factory=list)

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.port}"

    def spawn(self, name: str, *args: str, env: dict[str, str] | None = None,
              prefix: tuple[str, ...] = (), role: str = "",
              ready_check: Callable[[], bool] | None = None) -> Proc:
        """Run `fleet ARGS` (after `prefix`, e.g. `ip netns exec NS`) with its log in tmp."""
        log_path = self.tmp / f"{name}-{len(self.procs)}.log"
        with log_path.open("wb") as fh:
            popen = subprocess.Popen([*prefix, sys.executable, "-m", "fleet_cli", *args], cwd=ROOT,
                                     stdout=fh, stderr=subprocess.STDOUT, env=env or child_env(),
                                     start_new_session=True)
        proc = Proc(name, popen, log_path, READY.get(role or args[0], ""), ready_check)
        self.procs.append(proc)
        return proc

    @staticmethod
    def ready(*procs: Proc) -> None:
        """Wait for processes started with wait=False (they start in parallel)."""
        for proc in procs:
            proc.ready()

    @staticmethod
    def joined(planner: Proc, *robots: str, timeout: float = 30.0) -> None:
        """Wait until the planner's registry has these robots' cards."""
        for name in robots:
            assert planner.wait_log(f"{name} joined", timeout), planner.log()

    def router(self, *, wait: bool = True) -> Proc:
        proc = self.spawn("router", "router", "--listen", self.endpoint)
        return proc.ready() if wait else proc

    def robot_file(self, spec: dict[str, Any], namespace: str | None = None) -> Path:
        spec = {**spec, "namespace": namespace or self.namespace,  # a spec may pick its router
                "zenoh": spec.get("zenoh") or {"connect": [self.endpoint]}}
        path = self.tmp / f"{spec['name']}-{uuid.uuid4().hex[:6]}.yaml"
        path.write_text(yaml.safe_dump(spec))
        return path

    def agents(self, *specs: dict[str, Any], namespace: str | None = None,
               wait: bool = True, extra: tuple[str, ...] = ()) -> Proc:
        args = ["agent", *extra]
        for spec in specs:
            args += ["--config", str(self.robot_file(spec, namespace))]
        label = specs[0]["name"] + (f"+{len(specs) - 1}" if len(specs) > 1 else "")
        names = [spec["name"] for spec in specs]
        proc = self.spawn(f"agent-{label}", *args, ready_check=None if namespace else
                          lambda: self.robots_alive(names))
        return proc.ready() if wait else proc

    def planner(self, site: Path, *extra: str, wait: bool = True, standby: bool = False) -> Proc:
        """A planner; `standby`: one started while another is active (ready once it says it
        stands by: only the active planner declares itself ready)."""
        # Missions in these tests give structured goals: loading MiniLM would only burn CPU.
        # Ready means a planner token that was not there before: a killed planner's token can
        # outlive it for a moment, and a restarted planner must not be taken for ready by it.
        before = set() if standby else set(self.ready_now("planner"))
        proc = self.spawn("planner", "planner", "--site", str(site), "--connect", self.endpoint,
                          "--namespace", self.namespace, "--no-warm-up", *extra,
                          ready_check=None if standby else
                          lambda: bool(set(self.ready_now("planner")) - before))
        if standby:
            proc.ready_text = "standing by"
        return proc.ready() if wait else proc

    def observer(self, db: Path, *, wait: bool = True) -> Proc:
        proc = self.spawn("observer", "observer", "--db", str(db), "--connect", self.endpoint,
                          "--namespace", self.namespace,
                          ready_check=lambda: bool(self.ready_now("observer")))
        return proc.ready() if wait else proc

    # readiness on the bus

    def _probe(self):
        """The harness's own session for readiness queries (opened once the router is up)."""
        if getattr(self, "_probe_session", None) is None:
            self._probe_session = self.session()
        return self._probe_session

    def ready_now(self, role: str) -> list[str]:
        from fleet_bus.readiness import ready_members
        from protocol.keys import Keys

        try:
            return ready_members(self._probe(), Keys(self.namespace), role, timeout=0.5)
        except Exception:  # no router yet: not ready
            return []

    def robots_alive(self, names: list[str]) -> bool:
        from protocol.keys import Keys

        keys = Keys(self.namespace)
        try:
            alive = {str(r.ok.key_expr) for r in self._probe().liveliness().get(
                keys.any_robot_alive(), timeout=0.5) if r.ok is not None}
        except Exception:  # no router yet: not ready
            return False
        return all(keys.robot_alive(n) in alive for n in names)

    def session(self, **settings: Any):
        from fleet_bus.zenoh_config import open_session, settings_from

        values = {"connect": [self.endpoint], "connect_timeout_s": 10.0, **settings}
        session = open_session(settings_from(values, env={}))
        self.sessions.append(session)
        return session

    def registry(self, namespace: str | None = None):
        from fleet_bus.registry import FleetRegistry
        from protocol.keys import Keys

        reg = FleetRegistry(self.session(), Keys(namespace or self.namespace)).start()
        self.closers.append(reg.close)
        return reg

    def __enter__(self) -> Fleet:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        for closer in reversed(self.closers):
            closer()
        # all at once: each process's shutdown takes its own seconds, not the sum of them
        live = [p for p in reversed(self.procs) if p.alive()]
        for proc in live:
            proc.popen.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 8.0
        for proc in live:
            try:
                proc.popen.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
        for session in self.sessions:
            session.close()
