"""`fleet up FLEET.yaml`: router, observer, planner and agents as child processes, with logs.

```yaml
namespace: fleet/demo
router: {listen: [tcp/127.0.0.1:7447]}
planner: {site: office, backend: symbolic, max_missions: 4}
observer: {db: runs/fleet.db}
agents:                      # one child process per entry
  - deploy/robots/ro_arm1.yaml           # a robot file
  - {name: ro_dog1, workload: 3000, position: position#1, skills: [...]}   # an inline robot
  - [deploy/robots/ro_car1.yaml, deploy/robots/ro_car2.yaml]              # several in one
```
Secure mode: a `security: {certs: DIR}` section (DIR made by `fleet certs DIR --fleet FILE`)
makes the router listen on tls/ only, with mutual TLS and an ACL generated from this file
(fleet_bus.secure), and gives every child its own certificate; the certificates are checked
before anything starts. `fleet join ROBOT.yaml --run LOGS` adds a robot to a running fleet: it
is certified, the router restarts with the robot in its ACL, and its agent starts.

Relative paths are relative to the fleet file. Children start in that order (each waits for
the one before to say it is ready) and stop in the reverse order on Ctrl-C or SIGTERM: SIGTERM
first, SIGKILL after `stop_timeout_s`.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from protocol.errors import FleetError

from .output import console

READY = {"router": "listening on", "observer": "observer ready", "planner": "planner ready",
         "agent": "agent(s) running", "sim": "sim world ready"}


class FleetFileError(FleetError, ValueError):
    """A fleet file that cannot be used; the message names the file and the field."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class RouterSpec(_Section):
    listen: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:7447"], min_length=1)
    program: Literal["fleet", "zenohd"] = "fleet"  # zenohd: Eclipse's router binary, on PATH


class PlannerSpec(_Section):
    site: str
    backend: str = "symbolic"
    max_missions: int = Field(default=4, ge=1, le=256)
    call_timeout_s: float = Field(default=60.0, gt=0, le=3600)
    warm_up: bool = True  # load the backend's models before saying ready
    db: str | None = None  # the planner's store: missions and belief survive its restarts
    sequential: bool = False  # one step at a time (the paper's mode), not a plan's graph
    wait_timeout_s: float = Field(default=300.0, gt=0, le=86400)  # for robots others hold


class ObserverSpec(_Section):
    db: str = "fleet.db"


class SecuritySpec(_Section):
    certs: str  # the folder `fleet certs` made: ca.crt, router.*, planner.*, ..., ro_X.*


class FleetSpec(_Section):
    namespace: str = "fleet/default"
    router: RouterSpec | None = Field(default_factory=RouterSpec)
    security: SecuritySpec | None = None
    planner: PlannerSpec | None = None
    observer: ObserverSpec | None = None
    agents: list[str | dict[str, Any] | list[str | dict[str, Any]]] = Field(default_factory=list)
    ready_timeout_s: float = Field(default=120.0, gt=0, le=600)  # the planner warms up first
    stop_timeout_s: float = Field(default=10.0, gt=0, le=600)

    @model_validator(mode="after")
    def _secure_router(self) -> FleetSpec:
        if self.security is None or self.router is None:
            return self
        if "listen" not in self.router.model_fields_set:
            self.router.listen = [e.replace("tcp/", "tls/", 1) for e in self.router.listen]
        plain = [e for e in self.router.listen if not e.startswith("tls/")]
        if plain:
            raise ValueError(f"router.listen {plain}: with a security section the router "
                             "listens on tls/HOST:PORT only")
        if any(isinstance(a, list) for a in self.agents):
            raise ValueError("agents: with a security section every robot has its own "
                             "certificate, so give each robot its own entry (no lists)")
        return self


def load_fleet_file(path: Path) -> FleetSpec:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        return FleetSpec.model_validate(data)
    except OSError as exc:
        raise FleetFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise FleetFileError(f"{path}: not valid YAML: {str(exc)[:200]}") from None
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "file"
        raise FleetFileError(f"{path}: {where}: {err['msg']}") from None


def _robot_name(entry: str | dict[str, Any], base: Path) -> str:
    if isinstance(entry, dict):
        return str(entry.get("name", ""))
    path = Path(entry) if Path(entry).is_absolute() else base / entry
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise FleetFileError(f"{path}: cannot read the robot file: {exc}") from None
    if not isinstance(data, dict) or not isinstance(data.get("name"), str):
        raise FleetFileError(f"{path}: a robot file needs a name")
    return data["name"]


def fleet_robots(spec: FleetSpec, base: Path) -> list[str]:
    """The names of the fleet file's robots, in order."""
    entries = [e for a in spec.agents for e in (a if isinstance(a, list) else [a])]
    return [_robot_name(e, base) for e in entries]


def _connect_endpoint(listen: str) -> str:
    """Where children connect for a router listening on `listen` (0.0.0.0 -> loopback)."""
    return listen.replace("/0.0.0.0:", "/127.0.0.1:").replace("/[::]:", "/[::1]:")


# A recording world encodes its GIF after SIGTERM: on a loaded machine that takes more than
# the fleet's usual stop timeout, and a kill then loses the mission's media.
STOP_GRACE_S = {"sim": 60.0}


@dataclass
class Child:
    role: str
    name: str
    popen: subprocess.Popen
    log: Path
    args: list[str] = field(default_factory=list)
    started: float = field(default_factory=time.monotonic)
    restarts: int = 0

    def ready(self) -> bool:
        return READY[self.role] in self.log.read_text(errors="replace")

    def stop(self, timeout: float) -> int:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                console.print(f"[red]kill[/] {self.name}: still running {timeout:.0f} s after "
                              "SIGTERM", highlight=False)
                self.popen.kill()
                self.popen.wait()
        return self.popen.returncode


class Supervisor:
    def __init__(self, spec: FleetSpec, base: Path, logs: Path) -> None:
        self.spec = spec
        self.base = base  # relative paths in the fleet file are relative to it
        self.logs = logs
        self.children: list[Child] = []
        self.connect = _connect_endpoint(spec.router.listen[0]) if spec.router else None
        self.robots = fleet_robots(spec, base)
        self.certs = Path(self._path(spec.security.certs)) if spec.security else None

    # the secure mode: checked certificates, generated router and client configs

    def check_certs(self) -> None:
        """Raise CertError (nothing is started) unless every certificate handed out is good."""
        from fleet_bus.secure import ROLES

        from .tlscerts import check

        if self.certs is not None:
            check(self.certs, [*ROLES, *self.robots])

    def zenoh_file(self, name: str) -> Path:
        """The generated zenoh config of `name` (router, a role or a robot), written now."""
        from fleet_bus.secure import client_config, router_config, write_json5

        assert self.certs is not None and self.spec.router is not None
        if name == "router":
            config = router_config(self.certs, self.spec.router.listen, self.spec.namespace,
                                   self.robots)
        else:
            config = client_config(self.certs, name, [self.connect])
        return write_json5(self.logs / "zenoh" / f"{name}.json5", config)

    def _link(self, name: str) -> list[str]:
        """How child `name` joins: its own certificate in secure mode, else the router's
        endpoint."""
        if self.certs is not None:
            return ["--zenoh-config", str(self.zenoh_file(name)), "--connect", self.connect]
        return ["--connect", self.connect] if self.connect else []

    def _path(self, value: str, *, example_ok: bool = False) -> str:
        """Relative paths are relative to the fleet file; a bare name may be an example site."""
        p = Path(value)
        if p.is_absolute():
            return str(p)
        candidate = self.base / p
        if example_ok and not p.suffix and not candidate.exists():
            return value
        return str(candidate)

    def _common(self, name: str) -> list[str]:
        return ["--namespace", self.spec.namespace, *self._link(name)]

    def router_command(self) -> tuple[str, str, list[str]]:
        assert self.spec.router is not None
        program = ["--program", self.spec.router.program]
        if self.certs is not None:
            return ("router", "router", ["router", "--zenoh-config",
                                         str(self.zenoh_file("router")), *program])
        return ("router", "router", ["router", *program, *sum((["--listen", e]
                                                               for e in self.spec.router.listen), [])])

    def agent_command(self, entry: str | dict[str, Any] | list, i: int) -> tuple[str, str, list]:
        files = [self._robot_file(r, i, j) for j, r in enumerate(
            entry if isinstance(entry, list) else [entry])]
        name = "+".join(Path(f).stem for f in files)
        robot = _robot_name(entry, self.base) if not isinstance(entry, list) else name
        return ("agent", name, ["agent", *sum((["--config", f] for f in files), []),
                                *self._common(robot)])

    def commands(self) -> list[tuple[str, str, list[str]]]:
        s, out = self.spec, []
        if s.router:
            out.append(self.router_command())
        if s.observer:
            out.append(("observer", "observer", ["observer", "--db", self._path(s.observer.db),
                                                 *self._common("observer")]))
        if s.planner:
            p = s.planner
            out.append(("planner", "planner", [
                "planner", "--site", self._path(p.site, example_ok=True), "--backend", p.backend,
                "--max-missions", str(p.max_missions), "--call-timeout-s", str(p.call_timeout_s),
                *([] if p.warm_up else ["--no-warm-up"]),
                *(["--sequential"] if p.sequential else []),
                "--wait-timeout-s", str(p.wait_timeout_s),
                *(["--db", self._path(p.db)] if p.db else []), *self._common("planner")]))
        for i, entry in enumerate(s.agents):
            out.append(self.agent_command(entry, i))
        return out

    def _robot_file(self, entry: str | dict[str, Any], i: int, j: int) -> str:
        if isinstance(entry, str):
            return self._path(entry)
        path = self.logs / "robots" / f"{entry.get('name', f'robot{i}-{j}')}.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump(entry))
        return str(path)

    def start(self, role: str, name: str, args: list[str], *, restarts: int = 0) -> Child:
        """Start a child and wait, with a visible status, until its readiness token is up."""
        return self.await_ready(self.spawn(role, name, args, restarts=restarts))

    def spawn(self, role: str, name: str, args: list[str], *, restarts: int = 0) -> Child:
        """Start a child without waiting for it (await_ready does)."""
        log = self.logs / f"{name}.log"
        with log.open("ab" if restarts else "wb") as fh:  # a restart keeps the earlier log
            popen = subprocess.Popen([sys.executable, "-m", "fleet_cli", *args], stdout=fh,
                                     stderr=subprocess.STDOUT, start_new_session=True,
                                     env={**os.environ, "PYTHONUNBUFFERED": "1"})
        child = Child(role, name, popen, log, list(args), restarts=restarts)
        self.children.append(child)
        return child

    def await_ready(self, child: Child) -> Child:
        self._wait_ready(child)
        console.print(f"[green]up[/] {child.name:<24} pid {child.popen.pid:<8} log {child.log}",
                      highlight=False)
        return child

    def _wait_ready(self, child: Child) -> None:
        from .readywatch import WHAT

        t0 = time.monotonic()
        what = WHAT.get(child.role, "ready")
        with console.status(f"waiting for {child.name} ({what})...") as status:
            while not self.ready_watch().ready(child.role, child.args, child.log):
                waited = time.monotonic() - t0
                if child.popen.poll() is not None or waited > self.spec.ready_timeout_s:
                    why = (f"exited with {child.popen.returncode}" if child.popen.poll()
                           is not None else f"not {what} after {waited:.0f} s")
                    raise FleetError(f"{child.name} did not start ({why}); see {child.log}")
                status.update(f"waiting for {child.name} ({what})... {waited:.0f} s")
                time.sleep(0.2)

    def ready_watch(self):
        """Readiness from the bus once the router is up (built on first use)."""
        if getattr(self, "_ready_watch", None) is None:
            from fleet_bus.zenoh_config import settings_from

            from .readywatch import ReadyWatch

            settings = None
            if self.connect:
                operator = self.zenoh_file("operator") if self.certs is not None else None
                settings = settings_from({"connect": [self.connect], "connect_timeout_s": 10.0,
                                          "config_file": str(operator) if operator else None},
                                         env={})
            self._ready_watch = ReadyWatch(settings, self.spec.namespace)
        return self._ready_watch

    def restart(self, child: Child) -> Child:
        """Start a dead child again (same command); the caller waited its backoff."""
        self.children.remove(child)
        return self.start(child.role, child.name, child.args, restarts=child.restarts + 1)

    def stop_all(self) -> None:
        if getattr(self, "_ready_watch", None) is not None:
            self._ready_watch.close()
        for child in reversed(self.children):
            code = child.stop(max(self.spec.stop_timeout_s, STOP_GRACE_S.get(child.role, 0.0)))
            console.print(f"[yellow]down[/] {child.name:<22} exit {code}", highlight=False)


def run_fleet(fleet_file: Path, logs: Path | None) -> int:
    from .joining import write_run_file
    from .signals import StopSignal

    spec = load_fleet_file(fleet_file)
    logs = logs or Path("runs") / f"up-{time.strftime('%Y%m%d-%H%M%S')}"
    logs.mkdir(parents=True, exist_ok=True)
    sup = Supervisor(spec, fleet_file.resolve().parent, logs)
    sup.check_certs()  # bad certificates: a clear error, nothing started
    if sup.certs is not None:
        sup.zenoh_file("operator")  # for `fleet mission --zenoh-config LOGS/zenoh/operator.json5`
    stop = StopSignal().install()
    stop.arm()  # from here on a signal only asks for an orderly stop
    try:
        for role, name, args in sup.commands():
            if stop.event.is_set():
                break
            sup.start(role, name, args)
        write_run_file(sup)
        console.print(f"fleet {spec.namespace} is up ({len(sup.children)} processes); "
                      "Ctrl-C stops it", highlight=False)
        return _watch(sup, stop)
    finally:
        sup.stop_all()


RESTART_BACKOFF_S = (1.0, 2.0, 4.0, 8.0, 16.0, 30.0)
STABLE_S = 60.0  # a child up this long starts its backoff over


def _watch(sup: Supervisor, stop) -> int:
    """Wait for the stop signal; restart a child that dies meanwhile, with backoff, saying so."""
    from .joining import take_joins

    due: dict[str, float] = {}  # child name -> when to restart it
    died = 0
    while not stop.event.wait(0.5):
        take_joins(sup)  # robots added by `fleet join`
        for child in list(sup.children):
            if child.popen.poll() is None:
                if time.monotonic() - child.started > STABLE_S:
                    child.restarts = 0
                continue
            if child.name not in due:
                died += 1
                wait = RESTART_BACKOFF_S[min(child.restarts, len(RESTART_BACKOFF_S) - 1)]
                due[child.name] = time.monotonic() + wait
                console.print(f"[red]exited[/] {child.name} with {child.popen.returncode}; "
                              f"restarting in {wait:g} s (restart {child.restarts + 1}); see "
                              f"{child.log}", highlight=False)
            elif time.monotonic() >= due[child.name]:
                del due[child.name]
                try:
                    sup.restart(child)
                    console.print(f"[green]restarted[/] {child.name}", highlight=False)
                except FleetError as exc:
                    console.print(f"[red]restart failed[/]: {exc}", highlight=False)
    return 1 if died else 0
