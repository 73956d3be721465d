"""The planner's prompt: one system prompt (prompts/system.md) and the description of one step.

A description is mission + environment + planning memory (the paper's state), plus the world
state now and this step's rejected proposals when there are any. Training samples and live
planning go through the same `describe`, so a fine-tune sees at run time exactly the text it
was trained on: `replay` rebuilds a reference prefix in the world model to get the same 'State now'
section that the live loop has (fleet_lab.datagen.sft uses it for training samples).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from functools import cache
from importlib import resources
from typing import Any

from protocol.actions import ParseError, parse_action
from protocol.site import RobotCard, Site
from protocol.skills import signature_from_schema

from .loop import Attempt, PlanningContext, StepRecord
from .world import WorldState

MemoryItem = str | StepRecord


@cache
def prompt_file(name: str) -> str:
    """A prompt shipped in fleet_planner/prompts/ (system.md, judge.md)."""
    return resources.files("fleet_planner.prompts").joinpath(name).read_text(encoding="utf-8").strip()


def system_prompt() -> str:
    return prompt_file("system.md")


def environment_json(site: Site, robots: Iterable[RobotCard]) -> dict[str, Any]:
    """The environment in MultiPlan+ spelling (skills as signatures: short, and what the paper's
    models were trained on)."""
    return {
        "Workspace": [{"name": w.name, "position_on_it": w.position_names} for w in site.workspaces],
        "Robot": [{"name": r.name, "kind": str(r.kind), "position": r.position, "workload": r.workload,
                   "skill": [signature_from_schema(s.model_dump()) for s in r.skills]}
                  for r in robots],
        "Object": [{"name": o.name, "position": o.position, "weight": o.weight} for o in site.objects],
        "User": [{"name": u.name, "position": u.position} for u in site.users],
    }


def _memory_lines(memory: Sequence[MemoryItem]) -> list[str]:
    lines = []
    for item in memory:
        if isinstance(item, str):
            lines.append(item)
        elif item.action is not None and not item.action.is_signal and item.result is not None:
            text = str(item.action)
            if not item.result.ok:
                text += f"  -> FAILED ({item.result.code}: {item.result.message})"
            lines.append(text)
    return [f"{i}. {line}" for i, line in enumerate(lines, 1)]


def _state_lines(state: WorldState) -> list[str]:
    lines = []
    for r in state.robots.values():
        lines.append(f"- {r.name} at {r.position}" + (f", holding {r.holding}" if r.holding else ""))
    for o in state.objects.values():
        if o.held_by:
            lines.append(f"- {o.name} held by {o.held_by}")
        else:
            lines.append(f"- {o.name} at {o.position}" + (f" (on {o.on})" if o.on else ""))
    return lines


def _rejected_lines(rejected: Sequence[Attempt]) -> list[str]:
    lines = []
    for a in rejected:
        shown = a.action or a.raw.strip().replace("\n", " ")[:200] or "(empty answer)"
        reason = a.meta.get("resolve_error") or a.reason
        lines.append(f"- {shown} was rejected: {a.code}: {reason}")
    return lines


def describe(task: str, site: Site, robots: Sequence[RobotCard], memory: Sequence[MemoryItem] = (),
             *, state: WorldState | None = None, rejected: Sequence[Attempt] = (),
             scenario: str | None = None) -> str:
    """The user message of one planning step.

    memory: executed actions as text (training samples) or the loop's StepRecords (live, where
    failed executions show with their reason)."""
    parts = ["# Mission"]
    if scenario:
        parts.append(f"Scenario: {scenario}")
    parts += [f"Task: {task.strip()}", "", "# Environment",
              json.dumps(environment_json(site, robots), separators=(", ", ": ")), "",
              "# Planning memory"]
    parts += _memory_lines(memory) or ["(nothing executed yet)"]
    if state is not None:
        parts += ["", "# State now", *_state_lines(state)]
    if rejected:
        parts += ["", "# Rejected proposals for this step", *_rejected_lines(rejected)]
    parts += ["", "# Next action", "Answer with the single next action or signal."]
    return "\n".join(parts)


def describe_context(ctx: PlanningContext) -> str:
    """describe() of a live planning step."""
    env = ctx.env
    return describe(ctx.mission.task, env.site, env.robots, ctx.memory, state=env.state,
                    rejected=ctx.rejected)


def replay(site: Site, robots: Sequence[RobotCard],
           prefix: Sequence[str]) -> tuple[WorldState, list[str]]:
    """The world state after a reference prefix, and its memory lines as the live loop shows
    them: a step the world model rejects changes nothing and is marked FAILED with the reason;
    one that is not an action at all is left out (the loop never executes it either)."""
    state = WorldState.build(site, robots)
    lines = []
    for text in prefix:
        try:
            action = parse_action(text)
        except ParseError:
            continue
        verdict, state = state.step(action)
        if not action.is_signal:
            lines.append(str(action) if verdict else
                         f"{action}  -> FAILED ({verdict.code}: {verdict.message})")
    return state, lines


def chat_messages(description: str, system: str | None = None) -> list[dict[str, str]]:
    return [{"role": "system", "content": system if system is not None else system_prompt()},
            {"role": "user", "content": description}]


def target_text(text: str) -> str:
    """A reference action in the display form the constrained decoders produce
    (`ro_x.skill(a, b)`); text that does not parse is kept as written."""
    try:
        return str(parse_action(text))
    except ParseError:
        return text
