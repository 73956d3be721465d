"""Solve a compiled problem with Fast Downward through unified-planning.

The default engine is `fast-downward-opt` (A* with LM-cut): the tasks are small, the optimal plan
is the one the action costs ask for (fewest robots, fewest moves), and most of the time is Fast
Downward's two processes (driver + translator), not the search. If the optimal search runs out of
its time budget, the satisficing `fast-downward` (LAMA-first) answers instead, without the cost
guarantee. There is no pure-Python fallback: without `up-fast-downward` installed, solving raises
PlannerUnavailable with the install hint.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

from protocol.errors import FleetError

from .compile import Compiled

OPTIMAL = "fast-downward-opt"
SATISFICING = "fast-downward"
DEFAULT_TIMEOUT_S = 10.0


class PlannerUnavailable(FleetError):
    """unified-planning or up-fast-downward is not installed."""


class PlannerError(FleetError):
    """Fast Downward failed for a reason other than 'no plan exists'."""


@dataclass(frozen=True, slots=True)
class Step:
    """One action of the solver's plan, in world names: schema name and its arguments."""

    schema: str
    args: dict[str, str]


@dataclass(slots=True)
class Solution:
    steps: list[Step] | None  # None: no plan exists (as far as the engine can tell)
    engine: str
    status: str
    ms: float
    timings: dict[str, float] = field(default_factory=dict)


_planners: dict[str, object] = {}
_lock = threading.Lock()


def _planner(name: str):
    """One engine instance per name and process (creating it checks the installation)."""
    with _lock:
        if name not in _planners:
            try:
                from unified_planning.shortcuts import OneshotPlanner, get_environment
            except ImportError as exc:
                raise PlannerUnavailable(
                    "the symbolic planner needs unified-planning and up-fast-downward: "
                    "pip install 'fleet-controller[planning]'") from exc
            get_environment().credits_stream = None
            try:
                _planners[name] = OneshotPlanner(name=name)
            except Exception as exc:  # UP raises its own hierarchy for a missing engine
                raise PlannerUnavailable(f"engine {name} is not available: {exc} "
                                         "(pip install up-fast-downward)") from exc
        return _planners[name]


def available() -> bool:
    try:
        _planner(OPTIMAL)
    except PlannerUnavailable:
        return False
    return True


def _decode(compiled: Compiled, plan) -> list[Step]:
    steps = []
    for ai in plan.actions:
        params = [p.name for p in ai.action.parameters]
        values = [compiled.names.get(v.object().name, v.object().name) for v in ai.actual_parameters]
        steps.append(Step(ai.action.name, dict(zip(params, values, strict=True))))
    return steps


def _run(compiled: Compiled, engine: str, timeout_s: float):
    from unified_planning.engines import PlanGenerationResultStatus as S

    result = _planner(engine).solve(compiled.problem, timeout=timeout_s)
    status = result.status
    if status in (S.SOLVED_OPTIMALLY, S.SOLVED_SATISFICING):
        return _decode(compiled, result.plan), status.name
    if status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
        return None, status.name
    if status == S.TIMEOUT:
        return "timeout", status.name
    log = " ".join(m.message for m in result.log_messages or [])[-300:]
    raise PlannerError(f"{engine} ended with {status.name}: {log}")


def solve(compiled: Compiled, *, timeout_s: float = DEFAULT_TIMEOUT_S, engine: str = OPTIMAL) -> Solution:
    """Plan for the compiled problem; falls back to the satisficing engine on a timeout."""
    t0 = time.perf_counter()
    steps, status = _run(compiled, engine, timeout_s)
    used = engine
    if steps == "timeout" and engine != SATISFICING:
        used = SATISFICING
        steps, status = _run(compiled, SATISFICING, timeout_s)
    if steps == "timeout":
        raise PlannerError(f"no plan within {timeout_s:.0f} s")
    return Solution(steps, used, status, (time.perf_counter() - t0) * 1e3)  # type: ignore[arg-type]
