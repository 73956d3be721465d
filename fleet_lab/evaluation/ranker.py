"""Train and judge the learned goal ranker (fleet_planner/symbolic/ranker.py).

Each task whose goals are known (hand-written dev records, generated records) is grounded by
goal inference with the rules alone; its candidate goal sets are labelled right or wrong
(calibrate.goals_right: the annotated goals, or the reference's signal). A task teaches the
ranker only where some candidate is right and there is more than one. Whether the ranker helps
is decided by cross-validation over the hand-written tasks (train on the other folds plus the
generated tasks, count right goal sets on the fold) and on a fresh generated set: `fleet eval
train-ranker`. Held-out files are refused (calibrate.records).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from fleet_planner.symbolic import ranker as R
from fleet_planner.symbolic.embeddings import Embedder
from fleet_planner.symbolic.feasibility import assess
from fleet_planner.symbolic.infer import infer
from fleet_planner.world import WorldState

from ..multiplan import Record
from .calibrate import goals_right
from .scoring import prepare


@dataclass(slots=True)
class Task:
    x: np.ndarray  # one row per candidate (ranker.FEATURES)
    ok: np.ndarray  # candidate k is right
    feasible_ref: bool  # the reference is feasible (a wrong signal there is a false impractical)
    impractical: np.ndarray  # candidate k gets an impractical signal
    rule_ok: bool  # the rules' goal set (no candidates: what inference gave)

    @property
    def teaches(self) -> bool:
        return len(self.ok) > 1 and bool(self.ok.any())


def tasks(recs: Iterable[Record], embedder: Embedder,
          advance: Callable[[], None] = lambda: None) -> list[Task]:
    out = []
    for record in recs:
        ref = prepare(record)
        if ref.flagged:
            advance()
            continue
        state = WorldState.build(record.site, record.robots)
        requester = record.site.users[0].name if record.site.users else None
        inf = infer(record.task, state, embedder, requester, rank=False)
        cands = R.candidates(inf, state, requester) if inf.chosen else []
        if not cands:
            imp = assess(ref.state, inf.goals).signal is not None
            out.append(Task(np.zeros((1, len(R.FEATURES))), np.array([goals_right(ref, inf.goals)]),
                            ref.goal.signal is None, np.array([imp]), goals_right(ref, inf.goals)))
            advance()
            continue
        sets = [R.goal_set(c, inf, state) for c in cands]
        ok = np.array([goals_right(ref, gs) for gs in sets])
        imp = np.array([assess(ref.state, gs).signal is not None for gs in sets])
        x = R.features(record.task, cands, inf, state, embedder, requester)
        out.append(Task(x, ok, ref.goal.signal is None, imp, bool(ok[0])))
        advance()
    return out


def fit(train: Sequence[Task], trained_on: str = "", l2: float = 1e-2) -> R.Ranker:
    groups = [(t.x, int(np.argmax(t.ok))) for t in train if t.teaches]
    return R.fit(groups, l2=l2, trained_on=trained_on)


@dataclass(slots=True)
class Score:
    tasks: int
    rule_right: float  # share of tasks whose goal set (or signal) is right, rules alone
    ranked_right: float  # with the ranker
    rule_false_impractical: float  # on feasible tasks
    ranked_false_impractical: float
    changed: int  # tasks where the ranker picked another candidate
    oracle: float = 0.0  # share of tasks where some candidate is right (the most a ranker can do)

    def line(self) -> str:
        return (f"{self.tasks} tasks: right {self.rule_right:.1%} rules -> {self.ranked_right:.1%} "
                f"ranker (some candidate right: {self.oracle:.1%}); false impractical on feasible "
                f"{self.rule_false_impractical:.1%} -> {self.ranked_false_impractical:.1%}; "
                f"{self.changed} changed")


def picks(model: R.Ranker, test: Sequence[Task]) -> list[tuple[Task, int]]:
    return [(t, int(np.argmax(model.scores(t.x))) if len(t.ok) > 1 else 0) for t in test]


def summary(picked: Sequence[tuple[Task, int]]) -> Score:
    feasible = [(t, k) for t, k in picked if t.feasible_ref]
    n, nf = max(1, len(picked)), max(1, len(feasible))
    return Score(len(picked), sum(t.rule_ok for t, _ in picked) / n,
                 sum(bool(t.ok[k]) for t, k in picked) / n,
                 sum(bool(t.impractical[0]) for t, _ in feasible) / nf,
                 sum(bool(t.impractical[k]) for t, k in feasible) / nf, sum(k != 0 for _, k in picked),
                 sum(bool(t.ok.any()) for t, _ in picked) / n)


def cross_validate(hand: Sequence[Task], generated: Sequence[Task], folds: int = 5) -> Score:
    """Each fold of the hand-written tasks picked by a ranker trained on the rest + generated."""
    picked: list[tuple[Task, int]] = []
    for f in range(folds):
        train = [t for i, t in enumerate(hand) if i % folds != f] + list(generated)
        picked += picks(fit(train), [t for i, t in enumerate(hand) if i % folds == f])
    return summary(picked)
