"""RPAS of one executed mission against the reference plan its operator submitted with it
(`fleet report`): the observer's records in plain values in, figures or a reason out."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from protocol.site import RobotCard, Site

from ..multiplan import Record
from .judge import RubricJudge
from .scoring import prepare, score


@dataclass(frozen=True, slots=True)
class RpasFigures:
    asr: float  # 0-100
    expert: float  # 0-100
    expert_label: str
    rpas: float
    goal_reached: bool
    exact_env: bool  # False: the environment was captured late (observer catch-up)
    plan: tuple[str, ...]


def mission_rpas(mission_id: str, task: str, reference: Sequence[str] | None,
                 env: tuple[Site | None, list[RobotCard], bool] | None,
                 plan: Sequence[str]) -> RpasFigures | str:
    """RPAS of the executed `plan` against `reference` with the offline rubric judge; a reason
    when it cannot be computed. `env` is the observer's (site, robots, exact) of the mission."""
    if not reference:
        return "no reference plan was submitted with this mission"
    if env is None or env[0] is None:
        return "the observer has no record of the mission's environment (site and robots)"
    site, robots, exact = env
    record = Record(id=mission_id, scenario="", task=task, site=site, robots=robots,
                    plan=list(reference))
    result, _ = score(prepare(record), list(plan), None, RubricJudge())
    return RpasFigures(100.0 * result.asr, result.expert, result.expert_label, result.rpas,
                       result.gcs, exact, tuple(plan))
