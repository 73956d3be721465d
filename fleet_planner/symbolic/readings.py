"""What goal inference (infer.py) returns: the chosen goals, each with what it beat and a
confidence from the margin, and the readings a question to the operator offers (the chosen goal
set, then the same with its least sure goal replaced by a runner-up; for a phrase that names
nothing here, "missing: ..." first and then the objects nearest it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .clauses import OBJ_MATCH, PLACE_MATCH
from .goals import MISSING, GoalSet, PlaceGoal, SkillGoal
from .spans import Scored

ASK_BELOW = 0.5  # a goal set this unsure becomes a question to the operator
# An object this close to a phrase that names nothing here is offered as what it may mean (the
# absent reading stays first; a mission asks, llm+p lets the model choose). On the dev parts,
# 0.35 offers the intended object for 15 of 18 that 0.25 finds, and asks of half as many absent
# things (62 against 116)
GUESS_MIN, MAX_GUESSES, GUESSED_CONFIDENCE = 0.35, 2, 0.4
MAX_CHOICES = 4


@dataclass(slots=True)
class GoalChoice:
    """One inferred goal with what it beat."""

    goal: PlaceGoal | SkillGoal
    score: float
    confidence: float
    phrase: str
    object_alternatives: list[Scored] = field(default_factory=list)
    place_alternatives: list[Scored] = field(default_factory=list)
    object_score: float = 1.0  # how well the phrase names the object

    def to_dict(self) -> dict[str, Any]:
        return {"goal": str(self.goal), "score": round(self.score, 3),
                "confidence": round(self.confidence, 3), "phrase": self.phrase,
                "object_alternatives": [a.to_dict() for a in self.object_alternatives[:3]],
                "place_alternatives": [a.to_dict() for a in self.place_alternatives[:3]]}


@dataclass(slots=True)
class Inference:
    goals: GoalSet
    chosen: list[GoalChoice] = field(default_factory=list)
    choices: list[list[str]] = field(default_factory=list)  # alternative goal sets, best first
    notes: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    calibrated: float | None = None  # the trained calibrator's probability (calibration.py)
    # goal sets that a phrase naming nothing here might mean ("the whiteboard pen": the marker?)
    guesses: list[list[str]] = field(default_factory=list)

    @property
    def heuristic_confidence(self) -> float:
        absent = GUESSED_CONFIDENCE if self.guesses else 1.0
        return min((c.confidence for c in self.chosen), default=absent if self.missing else 0.0)

    @property
    def confidence(self) -> float:
        return self.heuristic_confidence if self.calibrated is None else self.calibrated

    @property
    def ask(self) -> bool:
        """Unsure by the margins, or by the calibrator (it may add a question, never drop one)."""
        unsure = self.heuristic_confidence < ASK_BELOW or (
            self.calibrated is not None and self.calibrated < ASK_BELOW)
        return len(self.choices) > 1 and unsure


def margin_confidence(ranked: list[Scored], chosen: float) -> float:
    """From the margin over the runner-up and the score itself; 1 for an exact name."""
    if chosen >= 1.0 and (len(ranked) < 2 or ranked[1].score < 1.0):
        return 1.0
    nxt = ranked[1].score if len(ranked) > 1 else 0.0
    return max(0.0, min(1.0, 0.3 + 2.5 * (chosen - nxt) + 0.3 * (chosen - OBJ_MATCH)))


def readings(out: Inference) -> list[list[str]]:
    """The chosen goal set, then the same with its least sure goal replaced by a runner-up."""
    base = [str(c.goal) for c in out.chosen]
    if not base and out.missing and out.guesses:
        return [[MISSING + out.missing[0]], *out.guesses][:MAX_CHOICES]
    if not base:
        return []
    choices = [base, *(out.guesses if not out.missing else [])]  # a located guess: "missing" next
    weakest = min(range(len(out.chosen)), key=lambda i: out.chosen[i].confidence)
    c = out.chosen[weakest]
    for alt in [a for a in c.place_alternatives if a.score >= PLACE_MATCH][:2]:
        if isinstance(c.goal, PlaceGoal):
            choices.append([*base[:weakest], f"{c.goal.object}@{alt.name}", *base[weakest + 1:]])
    for alt in [a for a in c.object_alternatives if a.score >= OBJ_MATCH][:2]:
        text = (f"{alt.name}@{c.goal.label}" if isinstance(c.goal, PlaceGoal)
                else f"{c.goal.skill}:{alt.name}")
        choices.append([*base[:weakest], text, *base[weakest + 1:]])
    return [list(x) for x in dict.fromkeys(tuple(x) for x in choices)][:MAX_CHOICES]
