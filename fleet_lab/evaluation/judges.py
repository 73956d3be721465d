"""Judges by name, with the spec syntax of the planner's backends (fleet_planner.backends)."""

from __future__ import annotations

from typing import Any

from fleet_planner.backends import build, parse_spec

JUDGES: dict[str, str] = {
    "rubric": "fleet_lab.evaluation.judge:RubricJudge",
    "llm": "fleet_lab.evaluation.llm_judge:LLMJudge",
}


def create_judge(text: str, *, allow_import: bool = False) -> Any:
    return build(parse_spec(text), JUDGES, "judge", allow_import)
