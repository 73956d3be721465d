"""MultiPlan+ records: read and write JSON lines, convert to Site + robot cards + plan and back.

Real files are untidy (DESIGN.md lists the quirks): lists written as strings ("[]" or a Python
literal with single quotes), lower-case keys, `constrains` for `workload`, either action syntax.
An unreadable record is reported with its line number and reason and skipped (strict: fatal).
Plans are kept as written; parsing and checking them is the caller's business, so metrics can
classify broken reference actions instead of losing them.
"""

from __future__ import annotations

import ast
import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from protocol.actions import END, Action, ParseError, parse_action
from protocol.errors import FleetError
from protocol.site import RobotCard, Site, kind_from_name
from protocol.skills import signature_from_schema

MAX_LINE_CHARS = 1_000_000


class RecordError(FleetError):
    """A record that cannot be read; `line` is 1-based (0 when not from a file)."""

    def __init__(self, line: int, reason: str, record_id: str | None = None) -> None:
        self.line = line
        self.reason = reason
        self.record_id = record_id
        where = f"line {line}" if line else ""
        if record_id:
            where = f"{where} ({record_id})" if where else record_id
        super().__init__(f"{where}: {reason}" if where else reason)


@dataclass(slots=True)
class Record:
    id: str
    scenario: str
    task: str
    site: Site
    robots: list[RobotCard]
    plan: list[str]  # as written in the file
    line: int = 0
    goals: list[str] = field(default_factory=list)  # annotated goals (GoalSpec texts), if any

    def parsed_plan(self) -> list[Action | ParseError]:
        out: list[Action | ParseError] = []
        for text in self.plan:
            try:
                out.append(parse_action(text))
            except ParseError as exc:
                out.append(exc)
        return out


@dataclass(slots=True)
class LoadResult:
    records: list[Record] = field(default_factory=list)
    errors: list[RecordError] = field(default_factory=list)
    lines: int = 0


@dataclass(frozen=True, slots=True)
class Sample:
    """One next-action sample: given the executed prefix, the next action to predict."""

    record_id: str
    step: int
    prefix: tuple[str, ...]
    target: str


# --- reading ---------------------------------------------------------------------------------
def _key(mapping: dict[str, Any], *names: str) -> Any:
    """Case-insensitive lookup of the first of `names` present."""
    lowered = {str(k).lower(): v for k, v in mapping.items()}
    for name in names:
        if name.lower() in lowered:
            return lowered[name.lower()]
    return None


def _as_list(value: Any, what: str) -> list[Any]:
    if value is None:
        return []
    if isinstance(value, str):
        text = value.strip()
        if not text:
            return []
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            try:
                value = ast.literal_eval(text)  # literals only: safe on untrusted text
            except (ValueError, SyntaxError, MemoryError, RecursionError) as exc:
                raise ValueError(f"{what} is a string that is not a list: {text[:60]!r}") from exc
    if isinstance(value, dict):
        return [value]
    if not isinstance(value, list | tuple):
        raise ValueError(f"{what} must be a list, got {type(value).__name__}")
    return list(value)


def _as_dict(value: Any, what: str) -> dict[str, Any]:
    if isinstance(value, str):
        try:
            value = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError, MemoryError, RecursionError) as exc:
            raise ValueError(f"{what} is not a mapping") from exc
    if not isinstance(value, dict):
        raise ValueError(f"{what} must be a mapping, got {type(value).__name__}")
    return value


def _workspace(raw: Any) -> dict[str, Any]:
    raw = _as_dict(raw, "a Workspace entry")
    positions = _as_list(_key(raw, "position_on_it", "positions", "position"), "position_on_it")
    return {"name": _key(raw, "name"), "positions": positions}


def _robot(raw: Any) -> RobotCard:
    raw = _as_dict(raw, "a Robot entry")
    name = str(_key(raw, "name") or "")
    workload = _key(raw, "workload", "constrains", "constraints", "constraint")
    skills = _as_list(_key(raw, "skill", "skills"), f"{name}'s skills")
    return RobotCard.model_validate({
        "name": name, "kind": kind_from_name(name.strip().lower()), "skills": skills,
        "workload": workload if workload is not None else 0, "position": _key(raw, "position"),
        "software_version": "multiplan", "driver": "kinematic",
    })


def record_from_dict(data: Any, line: int = 0) -> Record:
    """One MultiPlan+ record (already JSON-decoded) to a Record; raises RecordError."""
    rid = None
    try:
        data = _as_dict(data, "the record")
        rid = str(_key(data, "id") or f"line-{line}")
        mission = _as_dict(_key(data, "mission") or {}, "Mission")
        env = _as_dict(_key(data, "environment") or {}, "Environment")
        site = Site.model_validate({
            "name": str(_key(mission, "scenario") or "site"),
            "workspaces": [_workspace(w) for w in _as_list(_key(env, "workspace"), "Workspace")],
            "objects": [_as_dict(o, "an Object entry") for o in _as_list(_key(env, "object"), "Object")],
            "users": [_as_dict(u, "a User entry") for u in _as_list(_key(env, "user"), "User")],
        })
        robots = [_robot(r) for r in _as_list(_key(env, "robot"), "Robot")]
        plan = [str(a) for a in _as_list(_key(data, "planning", "plan"), "Planning")]
        task = _key(mission, "task")
        if not isinstance(task, str) or not task.strip():
            raise ValueError("Mission.Task is missing or empty")
        goals = [str(g) for g in _as_list(_key(data, "goals"), "Goals")]
        return Record(rid, str(_key(mission, "scenario") or ""), task.strip(), site, robots,
                      plan, line, goals)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        raise RecordError(line, f"{loc}: {msg}" if loc else msg, rid) from None
    except (ValueError, TypeError) as exc:
        raise RecordError(line, str(exc), rid) from None


def iter_records(lines: Iterable[str], *, strict: bool = False,
                 errors: list[RecordError] | None = None) -> Iterator[Record]:
    """Records from JSON lines; bad ones go to `errors` (or raise, when strict)."""
    for number, text in enumerate(lines, 1):
        if not text.strip():
            continue
        try:
            if len(text) > MAX_LINE_CHARS:
                raise RecordError(number, f"line is {len(text)} characters (limit {MAX_LINE_CHARS})")
            try:
                data = json.loads(text)
            except json.JSONDecodeError as exc:
                raise RecordError(number, f"not JSON: {exc.msg} at column {exc.colno}") from None
            yield record_from_dict(data, number)
        except RecordError as exc:
            if strict:
                raise
            if errors is not None:
                errors.append(exc)


def load(path: str | Path, *, strict: bool = False) -> LoadResult:
    path = Path(path)
    if not path.is_file():
        raise RecordError(0, f"no such file: {path}")
    result = LoadResult()
    with path.open(encoding="utf-8", errors="replace") as fh:
        lines = list(fh)
    result.lines = len(lines)
    result.records = list(iter_records(lines, strict=strict, errors=result.errors))
    return result


def load_record(spec: str) -> Record:
    """`FILE.jsonl:N` -> the N-th record (1-based, counting readable records)."""
    path, _, index = spec.rpartition(":")
    if not path or not index.isdigit() or int(index) < 1:
        raise RecordError(0, f"{spec!r}: write FILE.jsonl:N with N from 1")
    records = load(path).records
    n = int(index)
    if n > len(records):
        raise RecordError(0, f"{path} has {len(records)} readable record(s), no record {n}")
    return records[n - 1]


# --- writing ---------------------------------------------------------------------------------
def record_to_dict(site: Site, robots: Iterable[RobotCard], plan: Iterable[str], *, task: str,
                   scenario: str | None = None, record_id: str) -> dict[str, Any]:
    """The MultiPlan+ form, as the paper's files spell it."""
    return {
        "Mission": {"Scenario": scenario if scenario is not None else site.name, "Task": task},
        "Environment": {
            "Workspace": [{"name": w.name, "position_on_it": w.position_names}
                          for w in site.workspaces],
            "Robot": [{"name": r.name, "position": r.position, "workload": r.workload,
                       "skill": [signature_from_schema(s.model_dump()) for s in r.skills]}
                      for r in robots],
            "Object": [{"name": o.name, "position": o.position, "weight": o.weight}
                       for o in site.objects],
            "User": [{"name": u.name, "position": u.position} for u in site.users],
        },
        "Planning": list(plan),
        "id": record_id,
    }


def dump_record(record: Record) -> str:
    row = record_to_dict(record.site, record.robots, record.plan, task=record.task,
                         scenario=record.scenario, record_id=record.id)
    if record.goals:
        row["Goals"] = list(record.goals)
    return json.dumps(row)


def write(path: str | Path, records: Iterable[Record]) -> int:
    n = 0
    with Path(path).open("w", encoding="utf-8") as fh:
        for record in records:
            fh.write(dump_record(record) + "\n")
            n += 1
    return n


# --- next-action samples ---------------------------------------------------------------------
def next_action_samples(record: Record) -> list[Sample]:
    """prefix -> next action for every step, then -> endPlanning() unless the plan already ends
    in a signal (an impractical error or an explicit endPlanning)."""
    plan = list(record.plan)
    last = _try_parse(plan[-1]) if plan else None
    if last is None or not last.is_signal:
        plan.append(f"{END}()")
    return [Sample(record.id, t, tuple(plan[:t]), plan[t]) for t in range(len(plan))]


def _try_parse(text: str) -> Action | None:
    try:
        return parse_action(text)
    except ParseError:
        return None
