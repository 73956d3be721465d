"""Score one prediction against one record: metrics + MRED diagnosis + expert grade. No I/O.

`prepare` does the per-record work once (initial world state, the reference's goal, canonical
reference, next-action samples) so several planners reuse it; `score` is the hot path of
`fleet eval` and stays plain Python over dataclasses.

Goal-condition success: a record with annotated goals (`Goals`, as in fleet_lab/data) is judged
on them (any position of a goal workspace will do) with no impractical signal given; otherwise
on the reference's final placements. A record whose reference plan the world model rejects is
flagged (`gcs` None) and left out of the goal-condition share: doing nothing never earns credit
for a goal that the reference itself does not reach.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from fleet_planner.symbolic.goals import GoalError, GoalSet, from_specs
from fleet_planner.world import WorldState
from protocol.messages import GoalSpec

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
    goals: GoalSet | None = None  # the record's annotated goals, when it has some

    @property
    def flagged(self) -> bool:
        """The reference plan breaks the world model's rules: no goal credit is computed."""
        return self.goal.violations > 0 and self.goals is None


def annotated_goals(record: Record, state: WorldState) -> GoalSet | None:
    """The record's `Goals` as a GoalSet ('me' is the first user), None without them or when
    they do not fit the site (then the reference's placements are used)."""
    if not record.goals:
        return None
    first = record.site.users[0].name if record.site.users else None
    try:
        return from_specs([GoalSpec.parse(g) for g in record.goals], state, first)
    except (GoalError, ValueError):
        return None


def prepare(record: Record) -> Reference:
    state = WorldState.build(record.site, record.robots)
    return Reference(record, state, reference_goal(state, record.plan), m.canon_plan(record.plan),
                     next_action_samples(record), annotated_goals(record, state))


def goal_success(ref: Reference, diag: Diagnosis) -> bool | None:
    if ref.flagged:
        return None
    if ref.goals is None or ref.goal.signal is not None:
        return diag.goal_reached
    impractical = diag.signal is not None and diag.signal != "endPlanning"
    return not impractical and diag.final is not None and ref.goals.satisfied(diag.final)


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
                           goal_success(ref, diag), diag.types, diag.subtypes, diag.ending,
                           float(grade.score), grade.label, dict(grade.parts), tf_correct, tf_total)
    return result, diag
