"""A learned ranker over goal inference's candidate goal sets (optional; off where not trained).

Goal inference (infer.py) picks one goal set by rules and keeps, per goal, its runner-up
destinations and objects. This module turns those into candidate goal sets (the rule's choice,
and the same with one goal's destination or object replaced by a runner-up, or sent to the
requester), describes each by features (MiniLM similarity between the task and a plain-English
rendering of the candidate, how many of its name words the task contains, whether its
destination follows a source or a destination preposition, the inference's own scores, whether
the relaxed feasibility check accepts it) and scores them with a linear softmax model trained by
`fleet eval train-ranker` (fleet_lab/evaluation/ranker.py) on generated and hand-written dev
tasks. The weights are a JSON file in the user cache (`~/.cache/fleet/ranker/`, `FLEET_CACHE_DIR`
overrides `~/.cache/fleet`), never committed; missing or damaged, the rule choice stands. The
planner never trains it at run time.

OFF by default: inference uses a cached ranker only with `FLEET_GOAL_RANKER=1`. Measured
(bench/RESULTS.md, 2026-12-16), 5-fold cross-validation on the 259 hand-written dev tasks: the
rules are right on 98.5%, some candidate on 99.2%; the trained ranker changes no choice (98.5%),
and one ranking on the evidence alone (no rule prior) falls to 87.6% (fresh generated tasks:
99.0% -> 97.5%). The data it can learn from are tasks the rules were fitted on, where they are
rarely wrong; it stays off until data the rules were not fitted on say otherwise.
"""

from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from protocol import names as N

from . import lexicon as L
from .calibration import cache_root, load_weights, save_weights
from .feasibility import assess
from .goals import GoalSet, PlaceGoal, SkillGoal, build
from .words import DEST_PREPS, SOURCE_PREPS, name_words

if TYPE_CHECKING:
    from ..world import WorldState
    from .embeddings import Embedder
    from .infer import Inference

log = logging.getLogger(__name__)

FEATURES = ("is_rule", "cosine", "cosine_gain", "recall", "recall_gain", "place_swap",
            "object_swap", "to_requester", "alt_score_drop", "rule_conf", "dest_after_source",
            "dest_after_dest", "feasible", "feasible_loss")
VERSION = 1
MAX_ALTERNATIVES = 2  # runner-ups per goal and kind
MIN_ALT_SCORE = 0.45  # a runner-up below this is not a candidate
Goal = PlaceGoal | SkillGoal


def cache_path() -> Path:
    return cache_root() / "ranker" / f"goal-ranker-v{VERSION}.json"


def enabled() -> bool:
    """Opted in (FLEET_GOAL_RANKER=1): cross-validation did not show it helps (see above)."""
    return os.environ.get("FLEET_GOAL_RANKER", "").strip().lower() in ("1", "on", "true", "yes")


@dataclass(slots=True)
class Candidate:
    goals: list[Goal]
    kind: str = "rule"  # rule | place | object | requester
    swapped: int = -1  # index of the replaced goal
    drop: float = 0.0  # the rule's score for the replaced part minus the runner-up's

    @property
    def key(self) -> frozenset[str]:
        return frozenset(str(g) for g in self.goals)


def _targets(state: WorldState, name: str) -> frozenset[str] | None:
    if N.is_user(name):
        pos = state.user_position(name)
        return frozenset({pos}) if pos else None
    ws = next((w for w in state.site.workspaces if w.name == name), None)
    return frozenset(ws.position_names) if ws else None


def candidates(inf: Inference, state: WorldState, requester: str | None) -> list[Candidate]:
    """The rule's goal set first, then one-goal replacements by the inference's runner-ups."""
    base = [c.goal for c in inf.chosen]
    out = [Candidate(list(base))]
    for i, c in enumerate(inf.chosen):
        alts: list[Candidate] = []
        if isinstance(c.goal, PlaceGoal):
            places = [(a.name, a.score, "place") for a in c.place_alternatives
                      if a.score >= MIN_ALT_SCORE and a.name != c.goal.label][:MAX_ALTERNATIVES]
            if requester and c.goal.label != requester:
                places.append((requester, c.score, "requester"))
            for name, score, kind in places:
                targets = _targets(state, name)
                if targets and state.where(c.goal.object) not in targets:
                    alts.append(Candidate([*base[:i], PlaceGoal(c.goal.object, targets, name),
                                           *base[i + 1:]], kind, i, c.score - score))
        for a in [a for a in c.object_alternatives if a.score >= MIN_ALT_SCORE][:MAX_ALTERNATIVES]:
            goal = (PlaceGoal(a.name, c.goal.targets, c.goal.label) if isinstance(c.goal, PlaceGoal)
                    else SkillGoal(a.name, c.goal.skill))
            if isinstance(goal, PlaceGoal) and state.where(a.name) in goal.targets:
                continue
            alts.append(Candidate([*base[:i], goal, *base[i + 1:]], "object", i,
                                  c.object_score - a.score))
        out += alts
    seen: set[frozenset[str]] = set()
    return [c for c in out if not (c.key in seen or seen.add(c.key))]


def render(goal: Goal, requester: str | None) -> str:
    obj = " ".join(name_words(goal.object))
    if isinstance(goal, SkillGoal):
        return f"{goal.skill} the {obj}"
    if goal.label == requester:
        return f"bring me the {obj}"
    if N.is_user(goal.label):
        return f"bring the {obj} to the person"
    return f"put the {obj} on the {' '.join(name_words(goal.label))}"


def _tokens(task: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", task.lower())


def _recall(tokens: list[str], goals: list[Goal]) -> float:
    words = [w for g in goals for name in (g.object, g.label if isinstance(g, PlaceGoal) else "")
             if name and not N.is_user(name) for w in name_words(name)]
    if not words:
        return 0.0
    return sum(any(L.words_match(t, w) for t in tokens) for w in words) / len(words)


def _after(tokens: list[str], goal: Goal, preps: frozenset[str] | set[str]) -> float:
    """1 when a word of the goal's destination comes within three words after one of preps."""
    if not isinstance(goal, PlaceGoal) or N.is_user(goal.label):
        return 0.0
    words = name_words(goal.label)
    for i, t in enumerate(tokens):
        if t in preps and any(L.words_match(u, w) for u in tokens[i + 1:i + 4] for w in words):
            return 1.0
    return 0.0


def goal_set(cand: Candidate, inf: Inference, state: WorldState) -> GoalSet:
    """The candidate as the inference's goal set (what it found missing or unknown kept)."""
    return replace(build([g for g in cand.goals if isinstance(g, PlaceGoal)],
                         [g for g in cand.goals if isinstance(g, SkillGoal)], state),
                   missing=inf.goals.missing, actions=inf.goals.actions)


def features(task: str, cands: list[Candidate], inf: Inference, state: WorldState,
             embedder: Embedder, requester: str | None) -> np.ndarray:
    """One row per candidate (FEATURES order); gains are against the rule's candidate."""
    tokens = _tokens(task)
    texts = [" and ".join(render(g, requester) for g in c.goals) for c in cands]
    cos = np.asarray(embedder.similarity([task], texts)[0], dtype=np.float64)
    recall = np.array([_recall(tokens, c.goals) for c in cands])
    feasible = np.array([float(assess(state, goal_set(c, inf, state)).ok) for c in cands])
    rows = []
    for k, c in enumerate(cands):
        moved = c.goals[c.swapped] if c.swapped >= 0 else None
        conf = inf.chosen[c.swapped].confidence if c.swapped >= 0 else inf.heuristic_confidence
        rows.append([float(c.kind == "rule"), cos[k], cos[k] - cos[0], recall[k], recall[k] - recall[0],
                     float(c.kind == "place"), float(c.kind == "object"),
                     float(c.kind == "requester"), c.drop, conf if c.kind == "rule" else 0.0,
                     max((_after(tokens, g, SOURCE_PREPS) for g in ([moved] if moved else c.goals)),
                         default=0.0),
                     max((_after(tokens, g, DEST_PREPS) for g in ([moved] if moved else c.goals)),
                         default=0.0),
                     feasible[k], float(feasible[0] > feasible[k])])
    return np.asarray(rows, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Ranker:
    weights: tuple[float, ...]
    trained_on: str = ""

    def scores(self, x: np.ndarray) -> np.ndarray:
        return x @ np.asarray(self.weights)

    def save(self, path: Path | None = None) -> Path:
        return save_weights(path or cache_path(), VERSION, FEATURES, self.weights,
                            self.trained_on)


def fit(groups: list[tuple[np.ndarray, int]], *, l2: float = 1e-2, steps: int = 1500,
        trained_on: str = "") -> Ranker:
    """Softmax over each task's candidates (the right one's index), by gradient descent."""
    w = np.zeros(len(FEATURES))
    for _ in range(steps):
        grad = l2 * w
        for x, right in groups:
            z = x @ w
            p = np.exp(z - z.max())
            p /= p.sum()
            grad += (x.T @ p - x[right]) / len(groups)
        w -= 0.5 * grad
    return Ranker(tuple(float(v) for v in w), trained_on)


def apply(ranker: Ranker, inf: Inference, task: str, state: WorldState, embedder: Embedder,
          requester: str | None) -> Inference:
    """The inference with the ranker's best candidate in place of the rule's, said in a note."""
    cands = candidates(inf, state, requester)
    if len(cands) < 2:
        return inf
    best = int(np.argmax(ranker.scores(features(task, cands, inf, state, embedder, requester))))
    if best == 0:
        return inf
    pick = cands[best]
    old, new = inf.chosen[pick.swapped], pick.goals[pick.swapped]
    inf.chosen[pick.swapped] = replace(old, goal=new, phrase=f"{old.phrase} (ranker)")
    inf.goals = goal_set(pick, inf, state)
    inf.notes.append(f"the learned ranker chose {new} over the rules' {old.goal}")
    base = [str(g) for g in pick.goals]
    inf.choices = [base] + [c for c in inf.choices if c != base]
    return inf


_loaded: dict[Path, Ranker | None] = {}


def load(path: Path | None = None) -> Ranker | None:
    """The cached ranker, or None where there is none or it does not load (logged once)."""
    return load_weights(path or cache_path(), FEATURES, Ranker, _loaded, "goal ranker",
                        "the rules' choice stands")
