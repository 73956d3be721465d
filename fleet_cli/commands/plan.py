"""`fleet plan`: run the symbolic planner on a MultiPlan+ record or on site + robots files.

Prints the grounding (goals, each phrase's match with its score and runner-ups), then every step
with its verdict, then the outcome; `--json` prints one JSON object instead. Exit 0 when the
mission ended with endPlanning or an impractical signal, 1 when it failed or hit the step limit,
2 on bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer


def register(app: typer.Typer) -> None:
    app.command("plan")(plan)


def plan(
    record: str | None = typer.Option(None, "--record", help="a MultiPlan+ record: FILE.jsonl:N"),
    site: Path | None = typer.Option(None, "--site", help="site file (YAML or JSON)"),
    robots: Path | None = typer.Option(None, "--robots", help="robot cards file (YAML or JSON)"),
    task: str | None = typer.Option(None, "--task", help="the mission text (a record's by default)"),
    goal: list[str] = typer.Option([], "--goal", help="OBJECT@PLACE or SKILL:OBJECT (repeatable); "
                                                      "skips grounding"),
    requester: str | None = typer.Option(None, "--requester", help="user#k: where 'me' is"),
    max_steps: int = typer.Option(40, "--max-steps", min=1, max=1000),
    strict_world: bool = typer.Option(False, "--strict-world", help="ground robots stay on ws_ground"),
    as_json: bool = typer.Option(False, "--json", help="one JSON object on stdout"),
) -> None:
    """Plan a mission step by step with the symbolic planner (world-model execution, no robots)."""
    from ..output import fail

    inputs = _inputs(record, site, robots, task, fail)
    goals = _goals(goal, fail)
    task_text = (task if task is not None else inputs["task"]).strip()
    if not task_text and not goals:
        fail("UsageError", "the task is empty: give --task \"...\" or at least one --goal")
    if requester is not None and requester.strip().lower() not in {u.name for u in inputs["site"].users}:
        fail("UsageError", f"--requester {requester!r} is not a user of the site")
    result = _run(inputs, task_text, goals, requester, max_steps, strict_world, quiet=as_json)
    if as_json:
        import json

        typer.echo(json.dumps(result))
    else:
        _print(result)
    raise typer.Exit(0 if result["outcome"] in ("succeeded", "impractical") else 1)


def _inputs(record, site, robots, task, fail) -> dict[str, Any]:
    if record is not None and (site is not None or robots is not None):
        fail("UsageError", "give either --record FILE.jsonl:N or --site and --robots, not both")
    if record is not None:
        from fleet_lab.multiplan import load_record

        rec = load_record(record)
        return {"site": rec.site, "robots": rec.robots, "task": rec.task, "reference": rec.plan,
                "id": rec.id}
    if site is None or robots is None:
        fail("UsageError", "give --record FILE.jsonl:N, or --site SITE and --robots ROBOTS")
    from ..sitefiles import check_fleet, load_robots, load_site

    the_site = load_site(site)
    cards = load_robots(robots)
    check_fleet(the_site, cards, str(robots))
    return {"site": the_site, "robots": cards, "task": "", "reference": None, "id": None}


def _goals(texts: list[str], fail) -> list:
    from pydantic import ValidationError

    from protocol.messages import GoalSpec

    out = []
    for text in texts:
        try:
            out.append(GoalSpec.parse(text))
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err["loc"])
            msg = err["msg"].removeprefix("Value error, ")
            fail("GoalError", f"--goal {text!r}: {where + ': ' if where else ''}{msg}")
        except ValueError as exc:
            fail("GoalError", f"--goal: {exc}")
    return out


def _run(inputs, task, goals, requester, max_steps, strict, *, quiet: bool) -> dict[str, Any]:
    from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop
    from fleet_planner.symbolic.backend import SymbolicBackend

    from ..output import err_console

    backend = SymbolicBackend()
    cards = list(inputs["robots"])
    loop = PlanningLoop(backend, InProcessExecutor(), inputs["site"], lambda: cards, strict=strict)
    mission = Mission(task, goals=goals, requester=requester.strip().lower() if requester else None,
                      max_steps=max_steps)
    if quiet:
        record = loop.run(mission)
    else:
        with err_console.status("grounding and planning (the first run loads MiniLM)..."):
            record = loop.run(mission)
    return _summary(inputs, backend, record, strict)


def _summary(inputs, backend, record, strict: bool) -> dict[str, Any]:
    steps = []
    for s in record.steps:
        for a in s.attempts:
            verdict = "ok" if a.code is None else "rejected"
            steps.append({"step": s.step + 1, "action": a.action or a.raw, "verdict": verdict,
                          "code": a.code, "reason": a.reason or a.meta.get("reason", "")})
        if s.result is not None and not s.result.ok:
            steps[-1].update(verdict="failed", code=s.result.code, reason=s.result.message)
    out = {"id": inputs["id"], "task": record.mission.task,
           "grounding": backend.grounding.to_dict() if backend.grounding else None,
           "steps": steps, "plan": record.plan_text(), "outcome": record.state.value,
           "reason": record.reason, "signal": record.signal,
           "final": {k: v for k, v in record.final.placements().items()},
           "planner": [{"ms": round(p.total_ms, 1), "engine": p.engine, "status": p.status,
                        "steps": p.steps} for p in backend.stats]}
    if inputs["reference"] is not None:
        out["reference"] = _reference(inputs, record, strict)
    return out


def _reference(inputs, record, strict: bool) -> dict[str, Any]:
    from fleet_planner.world import WorldState
    from protocol.actions import ParseError, parse_action

    state = WorldState.build(inputs["site"], inputs["robots"], strict=strict)
    signal = None
    for text in inputs["reference"]:
        try:
            act = parse_action(text)
        except ParseError:
            continue
        if act.is_signal:
            signal = act.skill
            continue
        state = state.step(act)[1]
    ours = record.signal if record.signal not in (None, "endPlanning") else None
    theirs = signal if signal != "endPlanning" else None
    same = ours == theirs if (ours or theirs) else state.placements() == record.final.placements()
    return {"plan": inputs["reference"], "same_outcome": same}


def _print(result: dict[str, Any]) -> None:
    from ..output import console

    g = result["grounding"]
    if g:
        head = "[bold]Goals[/] (given; grounding skipped)" if g["embedder"] == "none" else (
            f"[bold]Grounding[/] ({g['embedder']}, {g['ms']:.0f} ms, confidence {g['confidence']:.2f})")
        console.print(head, highlight=False)
        console.print(f"  goals: {', '.join(g['goals']) or '(none)'}", highlight=False)
        if g["missing"]:
            console.print(f"  [yellow]not present[/]: {', '.join(g['missing'])}", highlight=False)
        for m in g["mentions"]:
            alts = ", ".join(f"{a['name']} {a['score']:.2f}" for a in m["alternatives"])
            chosen = ", ".join(m["chosen"]) or "nothing"
            console.print(f"  {m['role']} {m['phrase']!r} -> {chosen} ({m['score']:.2f})"
                          + (f"; runner-ups: {alts}" if alts else ""), highlight=False)
        for note in g["notes"]:
            console.print(f"  note: {note}", highlight=False)
        _print_choices(g, console)
    console.print("[bold]Steps[/]")
    for s in result["steps"]:
        tag = {"ok": "[green]ok[/]", "rejected": "[red]rejected[/]", "failed": "[red]failed[/]"}[s["verdict"]]
        extra = f" {s['code']}: {s['reason']}" if s["verdict"] != "ok" else \
            (f"  ({s['reason']})" if s["reason"] else "")
        console.print(f"  {s['step']:>2} {s['action']}  {tag}{extra}", highlight=False)
    ms = sum(p["ms"] for p in result["planner"])
    console.print(f"[bold]Outcome[/]: {result['outcome']} ({result['reason']}); planner "
                  f"{len(result['planner'])} call(s), {ms:.0f} ms", highlight=False)
    if "reference" in result:
        console.print(f"  same outcome as the reference plan: {result['reference']['same_outcome']}",
                      highlight=False)


def _print_choices(g: dict[str, Any], console) -> None:
    """The readings the planner chose among; when unsure, the question a mission would ask."""
    choices = g.get("choices") or []
    if len(choices) < 2:
        return
    head = ("[yellow]unsure[/]: a mission would ask the operator (fleet answer MISSION N); "
            "planning with 1" if g.get("ask") else "other readings")
    console.print(f"  {head}:", highlight=False)
    for i, choice in enumerate(choices, 1):
        console.print(f"    {i}. {', '.join(choice)}", highlight=False)
