"""Score one prediction against one record: metrics + MRED diagnosis + expert grade. No I/O.

`prepare` does the per-record work once (initial world state, the reference's goal, canonical
reference, next-action samples) so several planners reuse it; `score` is the hot path of
`fleet eval` and stays plain Python over dataclasses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from fleet_planner.world import WorldState

from ..multiplan import Record, Sample, next_action_samples
from . import metrics as m
from .diagnose import Diagnosis, Goal, diagnose, reference_goal
from .judge import Judge, JudgeSample


@dataclass(slots=True)
class Reference:
    record: Record
    state: WorldState
    goal: Goal
    canon: list[m.Canon]
    samples: list[Sample]


def prepare(record: Record) -> Reference:
    state = WorldState.build(record.site, record.robots)
    return Reference(record, state, reference_goal(state, record.plan), m.canon_plan(record.plan),
                     next_action_samples(record))


def score(ref: Reference, plan: Sequence[str], nexts: Sequence[str | None] | None,
          judge: Judge) -> tuple[m.SampleScore, Diagnosis]:
    """plan: the free-running prediction; nexts: one teacher-forced proposal per next-action
    sample of the reference (None: not predicted), or None when the mode was not run."""
    pred = m.canon_plan(plan)
    diag = diagnose(ref.state, plan, ref.goal)
    grade = judge.grade(JudgeSample(ref.record, tuple(plan), diag, ref.goal))
    tf_correct = tf_total = 0
    if nexts is not None:
        tf_total = len(ref.samples)
        tf_correct = sum(1 for s, p in zip(ref.samples, nexts, strict=False)
                         if p is not None and m.next_action_correct(p, s.target))
    result = m.SampleScore(ref.record.id, m.asr(pred, ref.canon), m.exact_match(pred, ref.canon),
                           diag.goal_reached, diag.types, diag.subtypes, diag.ending,
                           float(grade.score), grade.label, dict(grade.parts), tf_correct, tf_total)
    return result, diag
