"""The distributed runtime: `fleet router | agent | planner | observer | up` (processes) and
`fleet robots | mission | missions | cancel | report` (the operator's view).

Every zenoh session is built by fleet_bus.zenoh_config from these options, the file's
`zenoh:` section and FLEET_ZENOH_* variables (CLI wins). Packages are imported inside the
commands so `fleet --help` stays fast.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import typer

NS_HELP = "fleet namespace (env FLEET_NAMESPACE, default fleet/default)"


def register(app: typer.Typer) -> None:
    for name, fn in (("router", router), ("agent", agent), ("planner", planner),
                     ("observer", observer), ("up", up), ("join", join), ("robots", robots),
                     ("mission", mission), ("missions", missions), ("cancel", cancel),
                     ("report", report)):
        app.command(name)(fn)


# shared option plumbing

def _connect_opt() -> Any:
    return typer.Option(None, "--connect", "-e", help="zenoh endpoint to connect to (repeatable), "
                        "e.g. tcp/127.0.0.1:7447")


def _zenoh_file_opt() -> Any:
    return typer.Option(None, "--zenoh-config", help="zenoh JSON5 config file to start from")


def _namespace(value: str | None) -> str:
    from protocol.keys import DEFAULT_NAMESPACE, validate_namespace

    return validate_namespace(value or os.environ.get("FLEET_NAMESPACE") or DEFAULT_NAMESPACE)


def _settings(connect: list[str] | None = None, section: dict | None = None, **cli: Any):
    from fleet_bus.zenoh_config import settings_from

    return settings_from({"connect": connect or None, **cli}, section)


def _logging(level: str | None = None) -> None:
    level = (level or os.environ.get("FLEET_LOG") or "INFO").upper()
    logging.basicConfig(level=getattr(logging, level, logging.INFO),
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")


def _operator_settings(connect: list[str] | None, zenoh_config: Path | None, timeout: float):
    """Operator commands fail fast with a clear message when no router answers."""
    return _settings(connect, config_file=_path(zenoh_config), connect_timeout_s=timeout)


# processes

def router(
    listen: list[str] = typer.Option(None, "--listen", "-l",
                                     help="endpoint to listen on (repeatable; default: the "
                                     "--zenoh-config file's, else tcp/127.0.0.1:7447)"),
    connect: list[str] = _connect_opt(),
    zenoh_config: Path = _zenoh_file_opt(),
    lease_s: float = typer.Option(None, "--lease-s", help="transport lease in seconds (default 3)"),
    program: str = typer.Option("fleet", "--program", help="fleet (this Python zenoh) or zenohd "
                                "(Eclipse's router binary, on PATH), same settings"),
) -> None:
    """Run a zenoh router (the fleet's rendezvous point) until SIGTERM or Ctrl-C; SIGHUP
    re-reads its settings (and zenoh file: the ACL) and reopens it."""
    from ..routing import serve_router
    from ..signals import StopSignal

    _logging()

    def settings():
        return _settings(connect, mode="router", listen=listen or None, lease_s=lease_s,
                         config_file=_path(zenoh_config))

    _warn_plain(settings())
    if program not in ("fleet", "zenohd"):
        from ..output import fail
        fail("RouterError", f"--program {program!r}: use fleet or zenohd")
    stop = StopSignal().install()
    raise typer.Exit(serve_router(settings, program, stop.event))


def _warn_plain(settings) -> None:
    """The plain mode is for one machine: say so loudly when it is told to face a network."""
    from fleet_bus.zenoh_config import plain_exposure

    from ..output import err_console

    exposed = plain_exposure(settings)
    if exposed:
        err_console.print(
            f"[bold red]WARNING[/]: listening on {', '.join(exposed)} WITHOUT TLS: anyone who "
            "reaches it can read every key, announce a robot, call a skill or cancel a mission. "
            "Use the secure mode (deploy/README.md, Security) on a shared network.",
            highlight=False, soft_wrap=True)
        logging.getLogger("fleet.router").warning("plain (no TLS) listener beyond loopback: %s",
                                                  ", ".join(exposed))


def agent(
    config: list[Path] = typer.Option([], "--config", "-c",
                                      help="robot file (repeat to host several robots)"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
    schema: bool = typer.Option(False, "--schema", help="print the JSON schema of a robot "
                                "file (every driver's options) and exit"),
    shared_session: bool = typer.Option(False, "--shared-session", help="the robots of this "
                                        "process share one zenoh session (a simulation host "
                                        "with hundreds of robots; their files' zenoh sections "
                                        "must agree)"),
) -> None:
    """Run robot agents: liveliness token, card, skills, cancel, state; stop on SIGTERM."""
    from fleet_bus.zenoh_config import open_session
    from robot_agent.config import load_agent_config, robot_file_schema
    from robot_agent.host import run_agents

    from ..output import fail
    from ..signals import StopSignal

    if schema:
        import json

        print(json.dumps(robot_file_schema(), indent=2))
        return
    if not config:
        fail("UsageError", "give a robot file with --config (or --schema to see its fields)")
    _logging()
    configs = [load_agent_config(p) for p in config]
    if namespace:
        configs = [c.model_copy(update={"namespace": _namespace(namespace)}) for c in configs]
    names = [c.name for c in configs]
    if len(set(names)) != len(names):
        fail("AgentConfigError", f"the same robot name twice in {', '.join(names)}")
    zfile = _path(zenoh_config)
    if shared_session and any(c.zenoh != configs[0].zenoh for c in configs):
        fail("AgentConfigError", "--shared-session: the robot files name different zenoh "
             "settings; give them one zenoh section (or run them in separate processes)")
    stop = StopSignal().install()
    run_agents(configs, lambda c: open_session(_settings(connect, c.zenoh, config_file=zfile)),
               stop.event, on_ready=stop.arm, shared_session=shared_session)


def planner(
    site: str = typer.Option(..., "--site", help="site file (YAML/JSON), example site name, or "
                             "a MultiPlan+ record FILE.jsonl:N"),
    backend: str = typer.Option("symbolic", "--backend", help="the default backend spec, e.g. "
                                "symbolic or openai,model=NAME"),
    allow_backend: list[str] = typer.Option([], "--allow-backend", help="another backend spec "
                                            "a mission may choose by its label or name "
                                            "(repeatable), e.g. openai,model=qwen,label=qwen"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
    max_missions: int = typer.Option(4, "--max-missions", min=1, max=256,
                                     help="missions run concurrently; more wait queued"),
    call_timeout_s: float = typer.Option(60.0, "--call-timeout-s", min=0.1, max=3600,
                                         help="timeout of one tool call"),
    warm_up: bool = typer.Option(True, "--warm-up/--no-warm-up",
                                 help="load the backend's models at start, in the background"),
    sequential: bool = typer.Option(False, "--sequential", help="one step at a time, as in the "
                                    "paper (language-model backends always are); default: a "
                                    "plan's independent steps run at once"),
    wait_timeout_s: float = typer.Option(300.0, "--wait-timeout-s", min=0.1, max=86400,
                                         help="how long a mission waits for robots another "
                                         "mission holds (or a busy robot) before it fails"),
    db: Path = typer.Option(None, "--db", help="SQLite file for missions, events and belief "
                            "(restored at start; default: kept in memory only)"),
    resume: bool = typer.Option(True, "--resume/--no-resume", help="resume missions that were "
                                "running at a restart (else end them: 'planner restarted')"),
    link_grace_s: float = typer.Option(None, "--link-grace-s", min=0, max=3600,
                                       help="how long a robot lost mid-step may take to come "
                                       "back before the planner replans (default: lease + 5 s)"),
) -> None:
    """Serve mission submit/status/cancel and run missions over the live fleet. A second
    planner on the same namespace stands by and takes over if the first one goes."""
    from fleet_bus.zenoh_config import open_session
    from fleet_planner.service import backend_factory, serve_planner

    from ..signals import StopSignal

    _logging()
    loaded_site = _load_site(site)
    import threading

    from fleet_planner.linkloss import DEFAULT_GRACE_S

    warmed = threading.Event()  # the planner says ready once its backend can plan
    backends = backend_factory(backend, allowed=allow_backend, warm_up=warm_up, warmed=warmed)
    stop = StopSignal().install()
    with open_session(_settings(connect, config_file=_path(zenoh_config))) as session:
        stop.arm()
        serve_planner(session, _namespace(namespace), loaded_site, backends, stop.event,
                      max_missions=max_missions, call_timeout_s=call_timeout_s,
                      sequential=sequential, wait_timeout_s=wait_timeout_s,
                      db=_path(db), resume=resume, ready=warmed,
                      link_grace_s=DEFAULT_GRACE_S if link_grace_s is None else link_grace_s)


def _load_site(spec: str):
    import re

    if re.search(r"\.jsonl:\d+$", spec):
        from fleet_lab.multiplan import load_record

        return load_record(spec).site
    from ..sitefiles import load_site

    return load_site(spec)


def _path(value: Path | None) -> str | None:
    return str(value) if value else None


def observer(
    db: Path = typer.Option(Path("fleet.db"), "--db", help="SQLite file to write"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
) -> None:
    """Record missions, steps, events and robots into SQLite (WAL)."""
    from fleet_bus.zenoh_config import open_session
    from fleet_observer.observer import serve_observer

    from ..signals import StopSignal

    _logging()
    stop = StopSignal().install()
    with open_session(_settings(connect, config_file=_path(zenoh_config))) as session:
        stop.arm()
        serve_observer(db, _namespace(namespace), session, stop.event)


def up(
    fleet_file: Path = typer.Argument(..., help="fleet file: router, planner, observer, agents"),
    logs: Path = typer.Option(None, "--logs", help="folder for the children's logs "
                              "(default runs/up-<time>)"),
) -> None:
    """Start router, planner, observer and agents as child processes; Ctrl-C stops them all."""
    from ..supervisor import run_fleet

    raise typer.Exit(run_fleet(fleet_file, logs))


def join(
    robot_file: Path = typer.Argument(..., help="the new robot's file"),
    run: Path = typer.Option(..., "--run", help="the --logs folder of the running `fleet up`"),
    timeout_s: float = typer.Option(30.0, "--timeout-s", min=1, max=600),
) -> None:
    """Add a robot to a running `fleet up`: certified (secure mode), in the router's ACL, its
    agent started; returns once the whole fleet is seen again."""
    from ..joining import request_join
    from ..output import console

    name, started, whole = request_join(run, robot_file, timeout_s)
    console.print(f"{name} joined: agent running after {started:.2f} s, fleet whole again after "
                  f"{whole:.2f} s", highlight=False)


# the operator's view

def robots(
    watch: bool = typer.Option(False, "--watch", "-w", help="keep the table live"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
    wait_s: float = typer.Option(1.0, "--wait-s", help="how long to listen before printing"),
    as_json: bool = typer.Option(False, "--json", help="print JSON records (for scripts)"),
) -> None:
    """The robots alive now: kind, current call, position, load/limit, holding, health,
    battery, joined-at, last heard."""
    from ..operator import show_robots

    show_robots(_operator_settings(connect, zenoh_config, 5.0), _namespace(namespace),
                watch=watch, wait_s=wait_s, as_json=as_json)


def mission(
    task: str = typer.Argument("", help="the mission in plain language"),
    goal: list[str] = typer.Option(None, "--goal", "-g", help="OBJECT@PLACE or SKILL:OBJECT"),
    wait: bool = typer.Option(False, "--wait", help="follow the mission to its end"),
    reference: Path = typer.Option(None, "--reference", help="reference plan, one action a line "
                                   "(for RPAS in fleet report)"),
    max_steps: int = typer.Option(40, "--max-steps", min=1, max=1000),
    timeout_s: float = typer.Option(None, "--timeout-s", min=0.1, help="with --wait: stop "
                                    "following after this long (exit 3; default: until it ends, "
                                    "across planner failovers)"),
    ready_timeout_s: float = typer.Option(120.0, "--ready-timeout-s", min=0.1,
                                          help="how long to wait for a planner able to plan"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
) -> None:
    """Submit a mission (once a planner is ready); with --wait, show its steps live and exit 0
    only if it succeeded."""
    from ..operator import submit_mission

    raise typer.Exit(submit_mission(_operator_settings(connect, zenoh_config, 5.0),
                                    _namespace(namespace), task=task, goals=goal or [],
                                    wait=wait, reference=reference, max_steps=max_steps,
                                    timeout_s=timeout_s, ready_timeout_s=ready_timeout_s))


def missions(
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
) -> None:
    """Missions the planner knows, newest first."""
    from ..operator import show_missions

    show_missions(_operator_settings(connect, zenoh_config, 5.0), _namespace(namespace))


def cancel(
    mission_id: str = typer.Argument(..., help="mission id"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
) -> None:
    """Cancel a mission (its running step is cancelled on the robot)."""
    from ..operator import cancel_mission

    raise typer.Exit(cancel_mission(_operator_settings(connect, zenoh_config, 5.0),
                                    _namespace(namespace), mission_id))


def report(
    mission_id: str = typer.Argument(..., help="mission id"),
    db: Path = typer.Option(Path("fleet.db"), "--db", help="the observer's SQLite file"),
    out: Path = typer.Option(None, "--out", help="Gantt chart PNG (default: beside the database)"),
) -> None:
    """Print a mission's timeline and write its Gantt chart (robots x time)."""
    from ..operator import print_report

    print_report(db, mission_id, out)
