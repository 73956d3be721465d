"""A small trained scorer on top of goal inference: how likely is the inferred goal set right?

Goal inference (infer.py) gives each goal a heuristic confidence from score margins. This module
turns what an inference saw (confidences, how the destination was found, runner-ups, notes) into
a calibrated probability with a logistic regression trained on generated and hand-written dev
tasks whose goals are known (`fleet eval calibrate`, fleet_lab/evaluation/calibrate.py; CPU,
seconds). The weights are a JSON file in the user cache (`~/.cache/fleet/calibration/`,
`FLEET_CACHE_DIR` overrides `fleet`), never committed: where it is missing or does not load, the
heuristic confidence is used unchanged, so the planner works without it. The probability only
decides the confidence reported and whether the planner asks the operator; it never changes
which goals are chosen.

Measured (bench/RESULTS.md, 2026-12-16): trained on the dev sets, where the rules are right on
~99% of tasks, it learns to be sure, and on the held-out tasks its Brier score is worse than the
heuristic confidence's (0.165 vs 0.111, 0.235 vs 0.163): it needs training data that the rules
were not fitted on before it is worth installing.
"""

from __future__ import annotations

import json
import logging
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .infer import Inference

log = logging.getLogger(__name__)

FEATURES = ("bias", "min_confidence", "mean_confidence", "min_score", "min_object_score",
            "goals", "skill_goals", "by_default", "by_person", "choices", "notes", "missing",
            "actions")
VERSION = 1


def cache_root() -> Path:
    """The user cache of trained goal-inference helpers (this calibrator, ranker.py)."""
    base = os.environ.get("FLEET_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        base = str(Path(xdg) / "fleet")
    return Path(base)


def cache_path() -> Path:
    return cache_root() / "calibration" / f"goal-confidence-v{VERSION}.json"


def features(inf: Inference) -> np.ndarray:
    """What an inference saw, as numbers (FEATURES order)."""
    chosen = inf.chosen
    conf = [c.confidence for c in chosen] or [0.0]
    why = [c.phrase.split(" -> ", 1)[1] if " -> " in c.phrase else "" for c in chosen]
    fallback = ("fetched for the requester", "the requester", "thrown away")
    return np.array([
        1.0, min(conf), sum(conf) / len(conf), min((c.score for c in chosen), default=0.0),
        min((c.object_score for c in chosen), default=0.0), min(len(chosen), 4) / 4,
        sum(type(c.goal).__name__ == "SkillGoal" for c in chosen) / max(1, len(chosen)),
        float(any(w.startswith(fallback) for w in why)), float(any(w.startswith("person") for w in why)),
        min(len(inf.choices), 4) / 4, min(len(inf.notes), 3) / 3, float(bool(inf.missing)),
        float(bool(inf.goals.actions))], dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Calibrator:
    weights: tuple[float, ...]
    trained_on: str = ""

    def probability(self, inf: Inference) -> float:
        z = float(np.dot(np.asarray(self.weights), features(inf)))
        return 1.0 / (1.0 + math.exp(-max(-30.0, min(30.0, z))))

    def save(self, path: Path | None = None) -> Path:
        return save_weights(path or cache_path(), VERSION, FEATURES, self.weights,
                            self.trained_on)


def fit(x: np.ndarray, y: np.ndarray, *, l2: float = 1e-2, steps: int = 3000,
        trained_on: str = "") -> Calibrator:
    """Logistic regression by gradient descent (the bias is not penalised)."""
    w = np.zeros(x.shape[1])
    penalty = np.full(x.shape[1], l2)
    penalty[0] = 0.0
    for _ in range(steps):
        p = 1.0 / (1.0 + np.exp(-np.clip(x @ w, -30, 30)))
        w -= 1.0 * ((x.T @ (p - y)) / len(y) + penalty * w)
    return Calibrator(tuple(float(v) for v in w), trained_on)


def brier(cal: Calibrator | None, rows: Sequence[tuple[Inference, bool]]) -> float:
    """Mean squared error of the probability (or of the heuristic confidence) against rightness."""
    if not rows:
        return float("nan")
    def p(inf: Inference) -> float:
        return cal.probability(inf) if cal else inf.heuristic_confidence
    return sum((p(inf) - float(ok)) ** 2 for inf, ok in rows) / len(rows)


_loaded: dict[Path, Calibrator | None] = {}


def load(path: Path | None = None) -> Calibrator | None:
    """The cached calibrator, or None where there is none or it does not load (logged once)."""
    return load_weights(path or cache_path(), FEATURES, Calibrator, _loaded,
                        "goal-confidence calibration", "heuristic confidence used")


def save_weights(path: Path, version: int, features: Sequence[str], weights: Sequence[float],
                 trained_on: str) -> Path:
    """A small model's weights over named features as JSON (what `load_weights` reads)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps({"version": version, "features": list(features),
                               "weights": list(weights), "trained_on": trained_on}),
                   encoding="utf-8")
    tmp.replace(path)  # never half a file for a process loading it now
    return path


def load_weights[T](path: Path, features: Sequence[str], make: Callable[[tuple, str], T],
                    memo: dict, what: str, fallback: str) -> T | None:
    """A small model saved as JSON weights over named features (the calibrator, the ranker):
    `make(weights, trained_on)`, or None where there is none or it does not load (logged
    once per path, remembered in `memo`)."""
    if path in memo:
        return memo[path]
    model = None
    if path.is_file():
        try:
            raw = json.loads(path.read_text(encoding="utf-8"))
            weights = tuple(float(v) for v in raw["weights"])
            if raw.get("features") != list(features) or not all(map(math.isfinite, weights)):
                raise ValueError("features or weights do not match this version")
            model = make(weights, str(raw.get("trained_on", "")))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            log.warning("%s %s does not load (%s): %s", what, path, exc, fallback)
    memo[path] = model
    return model
