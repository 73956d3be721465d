"""Predictions files: what a planner run elsewhere hands to `fleet eval --predictions`.

JSON lines, one per record: `{"id": "...", "plan": ["ro_x.skill(a)", ..., "endPlanning()"]}`,
optionally with `"next": [...]`, the teacher-forced proposals: entry t is the action proposed
after the first t reference steps (one per next-action sample of the reference, the closing
endPlanning() included; null where nothing was proposed). `Planning` or `prediction` are read
as `plan`, so a MultiPlan+ file is itself a predictions file. Steps are kept as written: an
unparsable step is scored (it never matches), not dropped.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from protocol.errors import FleetError

MAX_STEPS = 1000
MAX_STEP_CHARS = 4096


class PredictionsError(FleetError):
    """A predictions file that cannot be read; the message names the line and the problem."""


@dataclass(frozen=True, slots=True)
class Prediction:
    id: str
    plan: tuple[str, ...]
    next: tuple[str | None, ...] | None = None


def _steps(value: Any, what: str, *, nullable: bool) -> tuple[Any, ...]:
    if not isinstance(value, list):
        raise ValueError(f"{what} must be a list of action strings, got {type(value).__name__}")
    if len(value) > MAX_STEPS:
        raise ValueError(f"{what} has {len(value)} steps (limit {MAX_STEPS})")
    for i, step in enumerate(value, 1):
        if step is None and nullable:
            continue
        if not isinstance(step, str):
            raise ValueError(f"{what} step {i} must be a string, got {type(step).__name__}")
        if len(step) > MAX_STEP_CHARS:
            raise ValueError(f"{what} step {i} is {len(step)} characters (limit {MAX_STEP_CHARS})")
    return tuple(value)


def prediction_from_dict(data: Any) -> Prediction:
    if not isinstance(data, dict):
        raise ValueError(f"a line must be a JSON object, got {type(data).__name__}")
    rid = data.get("id")
    if not isinstance(rid, str | int) or isinstance(rid, bool) or str(rid).strip() == "":
        raise ValueError("'id' is missing or not a string")
    key = next((k for k in ("plan", "Planning", "prediction") if k in data), None)
    if key is None:
        raise ValueError(f"{rid}: no 'plan' list")
    plan = _steps(data[key], "plan", nullable=False)
    nexts = data.get("next")
    return Prediction(str(rid), plan, None if nexts is None else _steps(nexts, "next", nullable=True))


def read_predictions(path: str | Path) -> dict[str, Prediction]:
    path = Path(path)
    if not path.is_file():
        raise PredictionsError(f"no such file: {path}")
    out: dict[str, Prediction] = {}
    with path.open(encoding="utf-8", errors="replace") as fh:
        for number, line in enumerate(fh, 1):
            if not line.strip():
                continue
            try:
                pred = prediction_from_dict(json.loads(line))
            except json.JSONDecodeError as exc:
                raise PredictionsError(f"{path} line {number}: not JSON: {exc.msg}") from None
            except ValueError as exc:
                raise PredictionsError(f"{path} line {number}: {exc}") from None
            if pred.id in out:
                raise PredictionsError(f"{path} line {number}: id {pred.id!r} appears twice")
            out[pred.id] = pred
    return out


def prediction_to_dict(pred: Prediction) -> dict[str, Any]:
    data: dict[str, Any] = {"id": pred.id, "plan": list(pred.plan)}
    if pred.next is not None:
        data["next"] = list(pred.next)
    return data


def write_predictions(path: str | Path, preds: Iterable[Prediction]) -> int:
    n = 0
    with Path(path).open("w", encoding="utf-8") as fh:
        for pred in preds:
            fh.write(json.dumps(prediction_to_dict(pred)) + "\n")
            n += 1
    return n
