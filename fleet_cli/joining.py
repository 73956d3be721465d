"""Hot-adding a robot to a running `fleet up`: `fleet join ROBOT.yaml --run LOGS`.

The running supervisor keeps `LOGS/fleet-run.json` (namespace, router endpoint, certificates
folder, robots). `fleet join` certifies the robot (secure mode, with the fleet's CA), drops its
robot file into `LOGS/join/` and waits; the supervisor's watch loop (`take_joins`, every 0.5 s)
picks it up, rewrites the router's file with the robot in its ACL and makes the router reopen
(SIGHUP: zenoh reads an ACL only when it opens; every client reconnects by itself within about
a second) while the robot's agent starts, then writes `LOGS/joined/NAME` ("ok" or the error).
`fleet join` ends once a registry of its own sees every robot of the fleet again and prints how
long that took.
"""

from __future__ import annotations

import json
import shutil
import signal
import time
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from protocol.errors import FleetError

if TYPE_CHECKING:
    from .supervisor import Supervisor

RUN_FILE = "fleet-run.json"
POLL_S = 0.1


def write_run_file(sup: Supervisor) -> None:
    info = {"namespace": sup.spec.namespace, "connect": sup.connect,
            "certs": str(sup.certs) if sup.certs else None, "robots": sup.robots}
    (sup.logs / RUN_FILE).write_text(json.dumps(info, indent=2))


def take_joins(sup: Supervisor) -> None:
    """Start the robots dropped into LOGS/join/ (called from the supervisor's watch loop)."""
    inbox = sup.logs / "join"
    for path in sorted(inbox.glob("*.yaml")) if inbox.is_dir() else []:
        kept = sup.logs / "robots" / path.name
        kept.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(path, kept)
        name = kept.stem
        try:
            _join(sup, name, kept.resolve())
            outcome = "ok"
        except FleetError as exc:
            outcome = f"error: {exc}"
        (sup.logs / "joined").mkdir(exist_ok=True)
        (sup.logs / "joined" / name).write_text(outcome)


def _join(sup: Supervisor, name: str, robot_file: Path) -> None:
    from .tlscerts import check

    if name in sup.robots:
        raise FleetError(f"{name} is in the fleet already")
    if sup.certs is not None:
        check(sup.certs, [name])
    sup.robots.append(name)
    try:
        # The agent starts while the router restarts (its imports take the longer); it joins
        # the new router, or reconnects to it, by itself.
        agent = sup.spawn(*sup.agent_command(str(robot_file), len(sup.children)))
        if sup.certs is not None:
            _restart_router(sup)
        sup.await_ready(agent)
    except FleetError:
        sup.robots.remove(name)
        raise
    write_run_file(sup)


def _restart_router(sup: Supervisor) -> None:
    """Rewrite the router's file (the ACL with the new robot) and make it reopen (SIGHUP)."""
    router = next((c for c in sup.children if c.role == "router"), None)
    if router is None or router.popen.poll() is not None:
        raise FleetError("this fleet runs no router of its own: restart its router with the "
                         "new robot in the ACL by hand")
    sup.zenoh_file("router")
    before = _reopened(router.log)
    router.popen.send_signal(signal.SIGHUP)
    deadline = time.monotonic() + sup.spec.ready_timeout_s
    while _reopened(router.log) <= before:
        if router.popen.poll() is not None or time.monotonic() > deadline:
            raise FleetError(f"the router did not reopen with the new ACL; see {router.log}")
        time.sleep(POLL_S / 2)


def _reopened(log: Path) -> int:
    return log.read_text(errors="replace").count("listening on")


def request_join(run: Path, robot_file: Path, timeout_s: float) -> tuple[str, float, float]:
    """Hand `robot_file` to the fleet running with logs in `run`; returns (robot, seconds until
    its agent ran, seconds until the fleet was whole again)."""
    from .tlscerts import make

    info = _run_info(run)
    spec = yaml.safe_load(robot_file.read_text(encoding="utf-8")) if robot_file.is_file() else None
    if not isinstance(spec, dict) or not isinstance(spec.get("name"), str):
        raise FleetError(f"{robot_file}: not a robot file with a name")
    name = spec["name"]
    if name in info["robots"]:
        raise FleetError(f"{name} is in the fleet already")
    if info["certs"]:
        make(Path(info["certs"]), [name])
    t0 = time.monotonic()
    (run / "join").mkdir(exist_ok=True)
    marker = run / "joined" / name
    marker.unlink(missing_ok=True)
    tmp = run / "join" / f".{name}.part"
    shutil.copyfile(robot_file, tmp)
    tmp.rename(run / "join" / f"{name}.yaml")
    while not marker.is_file():
        if time.monotonic() - t0 > timeout_s:
            raise FleetError(f"the fleet in {run} did not take {name} within {timeout_s:.0f} s "
                             "(is its `fleet up` running?)")
        time.sleep(POLL_S)
    outcome = marker.read_text()
    if outcome != "ok":
        raise FleetError(f"{name} not added: {outcome.removeprefix('error: ')}")
    started = time.monotonic() - t0
    _wait_whole(run, [*info["robots"], name], t0 + timeout_s)
    return name, started, time.monotonic() - t0


def _run_info(run: Path) -> dict:
    try:
        return json.loads((run / RUN_FILE).read_text())
    except (OSError, ValueError):
        raise FleetError(f"{run}: no running fleet here (give the --logs folder of `fleet up`)") \
            from None


def _wait_whole(run: Path, robots: list[str], deadline: float) -> None:
    from fleet_bus.registry import FleetRegistry
    from fleet_bus.zenoh_config import open_session, settings_from
    from protocol.keys import Keys

    info = _run_info(run)
    values = {"connect_timeout_s": 10.0}
    if info["certs"]:
        values["config_file"] = str(run / "zenoh" / "operator.json5")
    else:
        values["connect"] = [info["connect"]]
    with open_session(settings_from(values)) as session, \
            FleetRegistry(session, Keys(info["namespace"])) as reg:
        whole = reg.wait_for(lambda r: set(robots) <= set(r), max(0.1, deadline - time.monotonic()))
    if not whole:
        raise FleetError(f"the fleet is not whole again: missing {sorted(set(robots) - set(reg.robots()))}")
