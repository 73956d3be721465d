"""The operator's commands: robots table, mission submit and follow, missions, cancel, report.

Thin: each builds a session from the settings it is given, calls fleet_planner's client, registry
or store, and renders with rich. Imported only when one of these commands runs.
"""

from __future__ import annotations

import json
import time
from datetime import datetime
from pathlib import Path

from pydantic import ValidationError
from rich.live import Live
from rich.markup import escape
from rich.table import Table

from fleet_bus.client import FleetClient, PlannerError
from fleet_bus.readiness import ready_members, wait_ready
from fleet_bus.registry import FleetRegistry, RobotEntry
from fleet_bus.zenoh_config import ZenohSettings, open_session
from fleet_observer.report import describe, gantt_png, timeline
from fleet_observer.store import Store
from protocol import messages as M
from protocol.keys import Keys
from protocol.results import executed_plan

from .output import console, fail

STATUS_POLL_S = 2.0  # while following, how often silence makes us ask the mission's status


def _clock(stamp: float | None) -> str:
    return datetime.fromtimestamp(stamp).strftime("%H:%M:%S") if stamp else "-"


def robot_row(e: RobotEntry, weights: dict[str, int], now: float) -> dict:
    """One robot as the operator sees it (the table's row and the --json record)."""
    card, state = e.card_now(), e.state
    holding = state.holding if state else None
    return {
        "robot": e.name, "kind": card.kind.value,
        "call": (state.call_id or "busy") if state and state.busy else "idle",
        "position": card.position, "holding": holding,
        "load_g": weights.get(holding) if holding else 0, "workload_g": card.workload,
        "health": state.health.value if state else None,
        "battery": state.battery if state else None,
        "joined_at": (state.up_since if state and state.up_since else e.alive_since),
        "last_heard_s": round(now - e.last_heard, 1) if e.last_heard else None,
        "skills": card.skill_names,
    }


def robots_table(robots: dict[str, RobotEntry], namespace: str,
                 weights: dict[str, int] | None = None) -> Table:
    table = Table(title=f"robots in {namespace} ({len(robots)})")
    width = max((len(n) for n in robots), default=5)
    table.add_column("robot", no_wrap=True, min_width=width)  # the name is never cut
    for col in ("kind", "call", "position", "load g", "holding", "health", "battery", "joined",
                "heard"):
        table.add_column(col)
    now = time.time()
    for _, e in sorted(robots.items()):
        r = robot_row(e, weights or {}, now)
        load = "?" if r["load_g"] is None else str(r["load_g"])
        table.add_row(r["robot"], r["kind"], r["call"], r["position"],
                      f"{load}/{r['workload_g']}", r["holding"] or "-", r["health"] or "-",
                      "-" if r["battery"] is None else f"{r['battery']:.0%}",
                      _clock(r["joined_at"]),
                      "-" if r["last_heard_s"] is None else f"{r['last_heard_s']:.1f}s ago")
    return table


def _weights(session, namespace: str) -> dict[str, int]:
    """Object weights from the planner's site (for the carried load); {} without a planner."""
    try:
        site = FleetClient(session, Keys(namespace), timeout_s=1.0).site()
    except PlannerError:
        return {}
    return {o.name: o.weight for o in site.objects}


def show_robots(settings: ZenohSettings, namespace: str, *, watch: bool, wait_s: float,
                as_json: bool = False) -> None:
    with open_session(settings) as session, FleetRegistry(session, Keys(namespace)) as reg:
        time.sleep(wait_s)  # liveliness history and cards arrive within a few round trips
        weights = _weights(session, namespace)
        if as_json:
            now = time.time()
            rows = [robot_row(e, weights, now) for _, e in sorted(reg.robots().items())]
            rows += [{"robot": n, "conflict": e.conflict} for n, e in sorted(reg.conflicted().items())]
            print(json.dumps(rows, indent=2))
            return
        if not watch:
            console.print(robots_table(reg.robots(), namespace, weights))
            _print_conflicts(reg)
            return
        with Live(robots_table(reg.robots(), namespace, weights), console=console,
                  refresh_per_second=4) as live:
            try:
                while True:
                    time.sleep(0.5)
                    live.update(robots_table(reg.robots(), namespace, weights))
            except KeyboardInterrupt:
                return


def _print_conflicts(reg: FleetRegistry) -> None:
    """Robots more than one session speaks for: never dispatched to (fleet_bus.registry)."""
    for name, entry in sorted(reg.conflicted().items()):
        console.print(f"[bold red]CONFLICTED[/] {name}: {escape(entry.conflict or '')}; not "
                      "dispatched to until one session alone speaks for it", highlight=False,
                      soft_wrap=True)


def _request(task: str, goals: list[str], reference: Path | None, max_steps: int) -> M.MissionRequest:
    try:
        specs = [M.GoalSpec.parse(g) for g in goals]
        plan = None
        if reference is not None:
            plan = [ln.strip() for ln in reference.read_text(encoding="utf-8").splitlines()
                    if ln.strip() and not ln.lstrip().startswith("#")]
        return M.MissionRequest(task=task, goals=specs, reference_plan=plan, max_steps=max_steps)
    except OSError as exc:
        fail("ReferenceError", f"{reference}: cannot read: {exc.strerror or exc}")
    except (ValueError, ValidationError) as exc:
        msg = exc.errors()[0]["msg"] if isinstance(exc, ValidationError) else str(exc)
        fail("MissionError", msg)


def submit_mission(settings: ZenohSettings, namespace: str, *, task: str, goals: list[str],
                   wait: bool, reference: Path | None, max_steps: int,
                   timeout_s: float | None = None, ready_timeout_s: float = 120.0) -> int:
    request = _request(task, goals, reference, max_steps)
    with open_session(settings) as session:
        keys = Keys(namespace)
        _wait_planner_ready(session, keys, ready_timeout_s)
        client = FleetClient(session, keys)
        with client.events() as feed:
            accepted = client.submit(request)
            console.print(f"mission [bold]{accepted.mission_id}[/] accepted", highlight=False)
            if not wait:
                return 0
            return _follow(client, feed, accepted.mission_id, timeout_s)


def _wait_planner_ready(session, keys: Keys, timeout_s: float) -> None:
    """A mission goes to a planner able to plan (its backend warmed up), with a visible wait;
    with no planner up at all (no candidacy token) it says so at once."""
    if not ready_members(session, keys, "planner") and not list(
            session.liveliness().get(keys.any_planner_leader(), timeout=1.0)):
        fail("PlannerError", f"no planner answered in {keys.namespace} (is `fleet planner` "
             "running there?)")
    with console.status("waiting for a planner able to plan...") as status:
        ready = wait_ready(session, keys, "planner", timeout_s, on_wait=lambda t: status.update(
            f"waiting for a planner able to plan ({t:.0f}/{timeout_s:.0f} s; is `fleet planner` "
            f"running in {keys.namespace}?)"))
    if not ready:
        fail("PlannerError", f"no planner was ready in {keys.namespace} within {timeout_s:g} s")


def _follow(client: FleetClient, feed, mission_id: str, timeout_s: float | None = None) -> int:
    """Print the mission's events as they come, across a planner failover; 0 if it succeeded,
    1 if it ended otherwise, 3 if `timeout_s` passed first (the mission goes on)."""
    seen: set[int] = set()
    t0: list[float] = []  # the first event's stamp, once seen
    started = last_heard = time.monotonic()
    with console.status(f"mission {mission_id} running...") as spinner:
        while True:
            if timeout_s is not None and time.monotonic() - started > timeout_s:
                console.print(f"gave up following {mission_id} after {timeout_s:g} s; it goes "
                              f"on (see `fleet missions`)", highlight=False)
                return 3
            event = feed.get(0.5)
            if event is not None and event.mission_id == mission_id:
                last_heard = time.monotonic()
                if _show(event, seen, t0):
                    return 0 if event.event.state == M.MissionState.SUCCEEDED else 1
                continue
            if time.monotonic() - last_heard > STATUS_POLL_S:  # events may have been missed
                last_heard = time.monotonic()
                try:
                    status = client.status(mission_id, with_events=True)
                except PlannerError as exc:  # a failover, or an outage: keep following
                    spinner.update(f"mission {mission_id}: no planner answers ({exc}); waiting")
                    continue
                spinner.update(f"mission {mission_id} running on planner {status.planner}...")
                ended = [e for e in status.events if _show(e, seen, t0)]
                if ended or status.state.finished:
                    return 0 if status.state == M.MissionState.SUCCEEDED else 1


def _show(event: M.MissionEvent, seen: set[int], t0: list[float]) -> bool:
    """Print an event once (times from the first one); True if it ends the mission."""
    if event.seq in seen:
        return False
    seen.add(event.seq)
    if not t0:
        t0.append(event.stamp)
    style = {"result": "green" if getattr(event.event, "result", None) and event.event.result.ok
             else "red", "rejected": "yellow", "ended": "bold"}.get(event.event.type, "")
    text = describe(event.event)
    clock = f"{event.stamp - t0[0]:7.2f}s"
    console.print(f"{clock}  [{style}]{escape(text)}[/]" if style else f"{clock}  {escape(text)}",
                  highlight=False)
    if isinstance(event.event, M.Question):
        console.print(f"          answer with: fleet answer {event.mission_id} N", highlight=False)
    return isinstance(event.event, M.Ended)


def answer_mission(settings: ZenohSettings, namespace: str, mission_id: str, choice: int) -> int:
    with open_session(settings) as session:
        ack = FleetClient(session, Keys(namespace)).answer(mission_id, choice)
    console.print(ack.message, highlight=False)
    return 0 if ack.ok else 1


def show_missions(settings: ZenohSettings, namespace: str) -> None:
    with open_session(settings) as session:
        client = FleetClient(session, Keys(namespace))
        try:
            info = client.planner_info()
        except PlannerError as exc:  # an outage is not an empty history
            fail("PlannerError", f"no planner answered, so no missions can be listed: {exc}")
        found = client.missions()
    restored = f", {info.restored} restored at its start" if info.restored else ""
    table = Table(title=f"missions in {namespace} ({len(found)}), answered by planner "
                        f"{info.planner}{restored}")
    for col in ("mission", "state", "task", "steps", "created", "reason"):
        table.add_column(col)
    for s in found:
        table.add_row(s.mission_id, s.state.value, s.task[:50], str(len(s.executed)),
                      _clock(s.created), s.reason[:60])
    console.print(table)


def cancel_mission(settings: ZenohSettings, namespace: str, mission_id: str) -> int:
    with open_session(settings) as session:
        ack = FleetClient(session, Keys(namespace)).cancel(mission_id)
    console.print(ack.message, highlight=False)
    return 0 if ack.ok else 1


def print_report(db: Path, mission_id: str, out: Path | None) -> None:
    with Store.reader(db) as store:
        mission = store.mission(mission_id)
        if mission is None:
            fail("NotFound", f"no mission {mission_id} in {db}")
        events, steps, env = store.events(mission_id), store.steps(mission_id), store.env(mission_id)
    console.print(f"[bold]mission {mission.id}[/]: {mission.state} - "
                  f"{escape(mission.task or '(goals)')}", highlight=False)
    table = Table(show_header=True)
    for col in ("t (s)", "seq", "event"):
        table.add_column(col)
    for line in timeline(events):
        table.add_row(f"{line.t:.2f}", str(line.seq), escape(line.text))
    console.print(table)
    # Beside the database by default, so reports land with the run they describe.
    png = gantt_png(mission, steps, out or Path(db).parent / f"{mission_id}-gantt.png")
    console.print(f"Gantt chart: {png}" if png else "no step was dispatched: no Gantt chart")
    for media in ("mission.gif", "final.png"):  # a simulated run records beside its database
        if (db.parent / media).is_file():
            console.print(f"simulation {media.split('.')[1]}: {db.parent / media}", highlight=False)
    try:
        from fleet_lab.evaluation.mission import mission_rpas
    except ImportError as exc:
        console.print(f"RPAS: not computed (evaluation code not available: {exc})", highlight=False)
        return
    figures = mission_rpas(mission.id, mission.task, mission.reference_plan, env,
                           executed_plan(e.event for e in events))
    if isinstance(figures, str):
        console.print(f"RPAS: not computed ({figures})", highlight=False)
        return
    note = "" if figures.exact_env else " (environment captured late: approximate)"
    console.print(escape(f"RPAS {figures.rpas:.2f} = mean(ASR {figures.asr:.2f}, expert "
                         f"{figures.expert:.2f} by the {figures.expert_label} judge); goal "
                         f"reached: {figures.goal_reached}{note}"), highlight=False)
