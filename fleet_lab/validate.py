"""Check the reference plans of a MultiPlan+ file against the world model."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from fleet_planner.world import WorldState
from protocol.actions import ParseError

from .multiplan import Record, RecordError, load

PARSE = "parse"  # a plan step that is not an action at all


@dataclass(frozen=True, slots=True)
class Violation:
    record_id: str
    line: int
    step: int  # 1-based
    action: str
    code: str
    message: str


@dataclass(slots=True)
class ValidationReport:
    path: str
    lines: int = 0
    records: int = 0
    skipped: list[RecordError] = field(default_factory=list)
    valid_plans: int = 0
    violations: list[Violation] = field(default_factory=list)

    @property
    def by_code(self) -> Counter[str]:
        return Counter(v.code for v in self.violations)


def check_record(record: Record, *, strict: bool = False) -> list[Violation]:
    state = WorldState.build(record.site, record.robots, strict=strict)
    found = []
    for step, (text, parsed) in enumerate(zip(record.plan, record.parsed_plan(), strict=True), 1):
        if isinstance(parsed, ParseError):
            found.append(Violation(record.id, record.line, step, text, PARSE, str(parsed)))
            continue
        verdict, state = state.step(parsed)
        if not verdict:
            found.append(Violation(record.id, record.line, step, text, str(verdict.code),
                                   verdict.message))
    return found


def validate_file(path: str | Path, *, strict_lines: bool = False,
                  strict_world: bool = False) -> ValidationReport:
    loaded = load(path, strict=strict_lines)
    report = ValidationReport(str(path), lines=loaded.lines, records=len(loaded.records),
                              skipped=loaded.errors)
    for record in loaded.records:
        found = check_record(record, strict=strict_world)
        report.violations.extend(found)
        report.valid_plans += not found
    return report
