"""Train the goal-confidence calibrator (fleet_planner/symbolic/calibration.py) from tasks whose
goals are known: generated MultiPlan+ tasks (fleet_lab.datagen) and hand-written dev files.

Each task is grounded by goal inference; the example is (what the inference saw, whether its
goal set is right): for an impractical reference, the same signal; otherwise goals that pass
feasibility and match the annotated goals (hand-written records) or hold in the reference's
final state on objects it changes (generated records). Held-out files are refused: they judge
the calibrator, they never train it. `fleet eval calibrate` is the command.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fleet_planner.symbolic.calibration import Calibrator, brier, features, fit
from fleet_planner.symbolic.embeddings import Embedder
from fleet_planner.symbolic.feasibility import assess
from fleet_planner.symbolic.goals import GoalSet
from fleet_planner.symbolic.infer import Inference, infer
from fleet_planner.world import WorldState
from protocol.errors import FleetError

from ..multiplan import Record, load, record_from_dict
from .scoring import Reference, prepare


class CalibrationError(FleetError):
    """Bad training input (a held-out file, no examples)."""


@dataclass(slots=True)
class Report:
    examples: int
    right: float  # share of examples whose inferred goals are right
    brier_heuristic: float  # on the last quarter, kept out of the fit
    brier_calibrated: float
    path: Path | None = None


def right(ref: Reference, inf: Inference) -> bool:
    return goals_right(ref, inf.goals)


def goals_right(ref: Reference, goals: GoalSet) -> bool:
    """The reference's signal, or goals that pass feasibility and are the intended ones."""
    verdict = assess(ref.state, goals)
    if ref.goal.signal is not None:
        return verdict.signal == ref.goal.signal
    if not verdict.ok or not goals:
        return False
    if ref.goals is not None:  # hand-written: the annotated goals, no more, no fewer
        return {str(g) for g in (*goals.places, *goals.skills)} == {
            str(g) for g in (*ref.goals.places, *ref.goals.skills)}
    goal = ref.goal
    return all(g.object in goal.changed and goal.placements.get(g.object) in g.targets
               for g in goals.places) and all(
        g.skill in goal.done.get(g.object, frozenset()) for g in goals.skills)


def records(paths: Sequence[Path], generated: int, seed: int) -> list[Record]:
    out: list[Record] = []
    for path in paths:
        if "heldout" in path.name:
            raise CalibrationError(f"{path}: a held-out file judges the calibrator, it never trains it")
        out += load(path).records
    if generated:
        from ..datagen.generate import Config, generate

        out += [record_from_dict(d) for d in generate(Config(tasks=generated, seed=seed))]
    return out


def examples(recs: Iterable[Record], embedder: Embedder,
             advance: Callable[[], None] = lambda: None) -> list[tuple[Inference, bool]]:
    rows = []
    for record in recs:
        ref = prepare(record)
        if ref.flagged:
            advance()
            continue
        requester = record.site.users[0].name if record.site.users else None
        inf = infer(record.task, WorldState.build(record.site, record.robots), embedder, requester)
        rows.append((inf, right(ref, inf)))
        advance()
    return rows


def train(rows: Sequence[tuple[Inference, bool]], trained_on: str) -> tuple[Calibrator, Report]:
    """Fit on every fourth example left out first (to report the Brier score), then on all."""
    if len(rows) < 20:
        raise CalibrationError(f"{len(rows)} examples: too few to train on (20 at least)")
    x = np.stack([features(inf) for inf, _ in rows])
    y = np.array([float(ok) for _, ok in rows])
    test = np.arange(len(rows)) % 4 == 3
    check = fit(x[~test], y[~test])
    kept = [r for r, t in zip(rows, test, strict=True) if t]
    report = Report(len(rows), float(y.mean()), brier(None, kept), brier(check, kept))
    return fit(x, y, trained_on=trained_on), report
