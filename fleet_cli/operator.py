"""The operator's commands: robots table, mission submit and follow, missions, cancel, report.

Thin: each builds a session from the settings it is given, calls fleet_planner's client, registry
or store, and renders with rich. Imported only when one of these commands runs.
"""

from __future__ import annotations

import time
from datetime import datetime
from pathlib import Path

from pydantic import ValidationError
from rich.live import Live
from rich.markup import escape
from rich.table import Table

from fleet_bus.client import FleetClient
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


def robots_table(robots: dict[str, RobotEntry], namespace: str) -> Table:
    table = Table(title=f"robots in {namespace} ({len(robots)})")
    for col in ("robot", "kind", "position", "holding"):
        table.add_column(col, no_wrap=True)
    for col in ("busy", "load g", "skills", "since"):
        table.add_column(col)
    for name, e in sorted(robots.items()):
        card, state = e.card_now(), e.state
        table.add_row(name, card.kind.value, card.position, (state.holding if state else None) or "-",
                      "busy" if state and state.busy else "", str(card.workload),
                      ", ".join(card.skill_names), _clock(e.alive_since))
    return table


def show_robots(settings: ZenohSettings, namespace: str, *, watch: bool, wait_s: float) -> None:
    with open_session(settings) as session, FleetRegistry(session, Keys(namespace)) as reg:
        time.sleep(wait_s)  # liveliness history and cards arrive within a few round trips
        if not watch:
            console.print(robots_table(reg.robots(), namespace))
            return
        with Live(robots_table(reg.robots(), namespace), console=console, refresh_per_second=4) as live:
            try:
                while True:
                    time.sleep(0.5)
                    live.update(robots_table(reg.robots(), namespace))
            except KeyboardInterrupt:
                return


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
                   wait: bool, reference: Path | None, max_steps: int) -> int:
    request = _request(task, goals, reference, max_steps)
    with open_session(settings) as session:
        client = FleetClient(session, Keys(namespace))
        with client.events() as feed:
            accepted = client.submit(request)
            console.print(f"mission [bold]{accepted.mission_id}[/] accepted", highlight=False)
            if not wait:
                return 0
            return _follow(client, feed, accepted.mission_id)


def _follow(client: FleetClient, feed, mission_id: str) -> int:
    """Print the mission's events as they come; 0 if it succeeded, 1 otherwise."""
    seen: set[int] = set()
    t0: list[float] = []  # the first event's stamp, once seen
    last_heard = time.monotonic()
    with console.status(f"mission {mission_id} running..."):
        while True:
            event = feed.get(0.5)
            if event is not None and event.mission_id == mission_id:
                last_heard = time.monotonic()
                if _show(event, seen, t0):
                    return 0 if event.event.state == M.MissionState.SUCCEEDED else 1
                continue
            if time.monotonic() - last_heard > STATUS_POLL_S:  # events may have been missed
                last_heard = time.monotonic()
                status = client.status(mission_id, with_events=True)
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
    return isinstance(event.event, M.Ended)


def show_missions(settings: ZenohSettings, namespace: str) -> None:
    with open_session(settings) as session:
        found = FleetClient(session, Keys(namespace)).missions()
    table = Table(title=f"missions in {namespace} ({len(found)})")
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
