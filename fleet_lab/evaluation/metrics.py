"""RPAS metrics: pure functions of canonical action sequences (DESIGN.md, 'RPAS').

Definitions (each has a hand-computed test in tests/test_eval_metrics.py):

- Canonical comparison: every step is parsed with `protocol.actions` and compared in canonical
  form (robot, skill and arguments lower-cased, spaces and quotes stripped, `none` kept), so
  `ro_Arm.pick( 'obj_cup' )` equals `pick(ro_arm, obj_cup)`. A step that does not parse is
  `None` and never equals anything, not even another unparsable step.
- Sequences are compared after dropping ONE trailing `endPlanning()`: MultiPlan+ reference plans
  leave the end implicit, planners say it. Impractical signals (`LoAError()`, ...) are steps like
  any other, so a reference `["LoAError()"]` has length 1.
- ASR top-k (per sample, in [0, 1]; tables show x100): length of the longest common prefix of
  prediction and reference over the reference length. A reference that is empty after the drop
  scores 1 when the prediction is empty too, else 0. A prediction longer than the reference is
  not penalised here (the ending error and exact match see it).
- Exact match: the two dropped sequences are equal step for step.
- Teacher-forced next-action accuracy: for each next-action sample (reference prefix of t steps
  -> step t+1, the closing `endPlanning()` included unless the reference ends in a signal, as
  `multiplan.next_action_samples` makes them), whether the one proposed action equals the
  target. Pooled over all samples of all records (micro average).
- Aggregates over samples: mean ASR, exact-match share, MRED type shares (the share of samples
  showing each type at least once), goal-condition success share, mean expert grade, and
  RPAS = mean(ASR x100, expert grade), which equals the mean of per-sample RPAS.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from protocol.actions import END, Action, ParseError, parse_action

Canon = str | None  # None: the step did not parse

END_CANON = f"{END}()"
_CACHE: dict[str, Canon] = {}
_ACTIONS: dict[str, Action | None] = {}
_CACHE_LIMIT = 500_000
MRED_TYPES = ("UE", "PoE", "PlE", "SE", "EE")
UE_SUBTYPES = ("UE_robot", "UE_skill", "UE_obj", "UE_pos")


def parsed(text: object) -> Action | None:
    """The action a step names, or None when it does not parse (memoised; Actions are frozen)."""
    if not isinstance(text, str):
        return None
    if text in _ACTIONS:
        return _ACTIONS[text]
    try:
        value: Action | None = parse_action(text)
    except ParseError:
        value = None
    if len(_ACTIONS) < _CACHE_LIMIT:
        _ACTIONS[text] = value
    return value


def canon(text: object) -> Canon:
    """Canonical form of one step, or None when it is not an action (memoised: hot path)."""
    if not isinstance(text, str):
        return None
    hit = _CACHE.get(text, "")
    if hit != "":
        return hit
    action = parsed(text)
    value = None if action is None else action.canonical()
    if len(_CACHE) < _CACHE_LIMIT:
        _CACHE[text] = value
    return value


def canon_plan(texts: Iterable[object]) -> list[Canon]:
    return [canon(t) for t in texts]


def drop_end(seq: Sequence[Canon]) -> Sequence[Canon]:
    """The sequence without one trailing endPlanning()."""
    return seq[:-1] if seq and seq[-1] == END_CANON else seq


def common_prefix(pred: Sequence[Canon], ref: Sequence[Canon]) -> int:
    n = 0
    for p, r in zip(pred, ref, strict=False):
        if p is None or p != r:
            break
        n += 1
    return n


def asr(pred: Sequence[Canon], ref: Sequence[Canon]) -> float:
    """ASR top-k of one sample in [0, 1]."""
    pred, ref = drop_end(pred), drop_end(ref)
    if not ref:
        return 1.0 if not pred else 0.0
    return common_prefix(pred, ref) / len(ref)


def exact_match(pred: Sequence[Canon], ref: Sequence[Canon]) -> bool:
    pred, ref = drop_end(pred), drop_end(ref)
    return len(pred) == len(ref) and common_prefix(pred, ref) == len(ref)


def next_action_correct(pred: object, target: object) -> bool:
    p = canon(pred)
    return p is not None and p == canon(target)


@dataclass(slots=True)
class SampleScore:
    """Everything scored for one record and one planner (a row of samples/{planner}.jsonl)."""

    id: str
    asr: float  # [0, 1]
    exact: bool
    gcs: bool | None  # goal-condition success; None: the reference is broken (flagged, left out)
    types: tuple[str, ...]  # MRED types shown, in MRED_TYPES order
    subtypes: tuple[str, ...]
    ending: str  # "" or why the ending is wrong
    expert: float  # 0-100
    expert_label: str
    expert_parts: dict[str, float] = field(default_factory=dict)
    tf_correct: int = 0
    tf_total: int = 0  # 0: no teacher-forced predictions for this sample

    @property
    def rpas(self) -> float:
        return (100.0 * self.asr + self.expert) / 2.0


@dataclass(slots=True)
class Summary:
    """One row of the table (percentages and grades on a 0-100 scale)."""

    planner: str
    n: int
    asr: float
    expert: float
    expert_label: str
    rates: dict[str, float]  # MRED type -> share of samples (%)
    subtype_rates: dict[str, float]
    rpas: float
    gcs: float
    exact: float
    tf_accuracy: float | None  # None: no teacher-forced predictions
    tf_samples: int
    flagged: int = 0  # samples left out of goal-condition success (broken reference)

    def as_dict(self) -> dict[str, object]:
        return {"planner": self.planner, "n": self.n, "ASR": self.asr, "expert": self.expert,
                "expert_label": self.expert_label, **self.rates, "RPAS": self.rpas,
                "goal_condition_success": self.gcs, "exact_match": self.exact,
                "teacher_forced_accuracy": self.tf_accuracy, "teacher_forced_samples": self.tf_samples,
                "gcs_flagged": self.flagged, "subtypes": dict(self.subtype_rates)}


def summarise(planner: str, scores: Sequence[SampleScore], subtypes: Iterable[str] = ()) -> Summary:
    n = len(scores)
    pct = 100.0 / n if n else 0.0
    rates = {t: sum(t in s.types for s in scores) * pct for t in MRED_TYPES}
    wanted = list(dict.fromkeys([*UE_SUBTYPES, *subtypes, *(t for s in scores for t in s.subtypes)]))
    sub = {t: sum(t in s.subtypes for s in scores) * pct for t in wanted}
    asr_mean = sum(s.asr for s in scores) * pct
    expert = sum(s.expert for s in scores) / n if n else 0.0
    labels = sorted({s.expert_label for s in scores}) or ["-"]
    tf_total = sum(s.tf_total for s in scores)
    tf_acc = 100.0 * sum(s.tf_correct for s in scores) / tf_total if tf_total else None
    judged = [s.gcs for s in scores if s.gcs is not None]
    gcs = 100.0 * sum(judged) / len(judged) if judged else 0.0
    return Summary(planner, n, asr_mean, expert, "+".join(labels), rates, sub,
                   (asr_mean + expert) / 2.0, gcs, sum(s.exact for s in scores) * pct, tf_acc,
                   tf_total, n - len(judged))
