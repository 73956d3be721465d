"""Expert grading: the Judge protocol and the offline RubricJudge.

A judge grades one prediction against its record on 0-100. To add one (the LLM judge lives in
fleet_planner/llm/), implement `label` and `grade(sample) -> Grade` and register its factory in
fleet_planner/backends.py JUDGES; `fleet eval --judge NAME[,key=value...]` then uses it. A judge
may read everything in JudgeSample: the mission text, site and robot cards (sample.record), the
reference and predicted plans, and the world model's verdicts (sample.diagnosis, sample.goal).
It raises JudgeError (or another FleetError) when it cannot grade; the run stops there and can
be resumed.

RubricJudge (label "rubric", deterministic, computed from the world model; it stands in for the
paper's expert and is labelled as such in every table and file):
- feasibility: share of the predicted steps before the first signal that the world model accepts
  (unparsable steps count as rejected); with no step at all: 100 for an impractical signal on an
  impractical task, or when the reference needed no step, else 0 (an empty plan with no signal
  on an impractical task earns nothing);
- goal: share of the objects the reference changes that end in their goal state; impractical
  reference: 100 for its signal, 25 for another impractical signal, else 0;
- efficiency: goal x min(1, (reference steps + 1) / (predicted steps + 1)), the +1 counting the
  ending so that an empty plan is defined;
- ending: 100 without an ending error, else 0;
- score = 0.25 feasibility + 0.40 goal + 0.20 efficiency + 0.15 ending.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from protocol.actions import IMPRACTICAL
from protocol.errors import FleetError

from ..multiplan import Record
from .diagnose import Diagnosis, Goal

RUBRIC = "rubric"
WEIGHTS = {"feasibility": 0.25, "goal": 0.40, "efficiency": 0.20, "ending": 0.15}


class JudgeError(FleetError):
    """A judge could not grade a sample (the message says why)."""


@dataclass(frozen=True, slots=True)
class Grade:
    score: float  # 0-100
    parts: dict[str, float] = field(default_factory=dict)  # criterion -> 0-100
    label: str = RUBRIC  # who graded: "rubric", or e.g. "llm:gpt-4o"
    reason: str = ""


@dataclass(frozen=True, slots=True)
class JudgeSample:
    record: Record
    prediction: tuple[str, ...]
    diagnosis: Diagnosis
    goal: Goal


class Judge(Protocol):
    label: str

    def grade(self, sample: JudgeSample) -> Grade:
        """0-100 for one prediction."""


class RubricJudge:
    """The deterministic stand-in for an expert (see the module docstring)."""

    label = RUBRIC

    def grade(self, sample: JudgeSample) -> Grade:
        diag, goal = sample.diagnosis, sample.goal
        rejected = sum(1 for v in diag.steps if v.code is not None and v.code != "EE")
        steps = diag.accepted + rejected
        if steps:
            feasibility = 100.0 * diag.accepted / steps
        else:
            right = diag.signal in IMPRACTICAL if goal.signal is not None else goal.steps == 0
            feasibility = 100.0 if right else 0.0
        goal_part = 100.0 * diag.goal_fraction
        if goal.signal is not None and diag.signal in IMPRACTICAL and diag.signal != goal.signal:
            goal_part = 25.0
        efficiency = goal_part * min(1.0, (goal.steps + 1) / (steps + 1))
        parts = {"feasibility": feasibility, "goal": goal_part, "efficiency": efficiency,
                 "ending": 0.0 if diag.ending else 100.0}
        score = sum(WEIGHTS[k] * v for k, v in parts.items())
        return Grade(round(score, 4), {k: round(v, 4) for k, v in parts.items()}, RUBRIC,
                     diag.ending)
