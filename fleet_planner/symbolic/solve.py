"""Solve a compiled problem with Fast Downward (up-fast-downward) through unified-planning.

Engines: `fast-downward-opt` (the default: A* with LM-cut, optimal for the action costs, which
ask for the fewest robots and moves) and `fast-downward` (LAMA-first, satisficing, no cost
guarantee; the fallback when the optimal search runs out of time). Both run up-fast-downward's
engine class with one change: the translator's intermediate file goes to the call's temporary
directory instead of the working directory (see Engine). Most of a call's time is Fast
Downward's two Python processes (driver, translator) starting; the search itself takes
milliseconds on MultiPlan+-sized tasks.

There is no pure-Python fallback: without up-fast-downward, solving raises PlannerUnavailable
with the install hint.
"""

from __future__ import annotations

import os
import resource
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from protocol.errors import FleetError

from .compile import Compiled

OPTIMAL = "fast-downward-opt"
SATISFICING = "fast-downward"
DEFAULT_TIMEOUT_S = 5.0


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
    cpu_ms: float = 0.0  # see _cpu_s


def _engine_classes() -> dict[str, type]:
    try:
        from up_fast_downward import FastDownwardPDDLPlanner
    except ImportError as exc:
        raise PlannerUnavailable(
            "the symbolic planner needs unified-planning and up-fast-downward: "
            "pip install 'fleet-controller[planning]'") from exc

    class Engine(FastDownwardPDDLPlanner):
        """Fast Downward with its translator output in the call's own temporary directory.
        By default it writes `output.sas` in the working directory, so two planners running at
        once (missions in parallel, or two processes in one directory) overwrite each other's
        task and fail with "Unexpected end of task"."""

        def _base_cmd(self, plan_filename: str) -> list[str]:
            sas = os.path.join(os.path.dirname(plan_filename), "output.sas")
            return [*super()._base_cmd(plan_filename), "--sas-file", sas]

        def _plan_from_str(self, problem, plan_str, get_item_named):
            # UP builds a whole PDDL grammar per call just to read the plan's lines (~30 ms)
            return _plan_reader(problem.environment).parse_plan_string(problem, plan_str, get_item_named)

    # The optimal configuration runs on the same class: our problems already have an atomic
    # goal (`finished`, set by the `finish` action), so the artificial goal action that UP's
    # optimal engine adds (a copy of the whole problem per call) is not needed.
    return {OPTIMAL: lambda: Engine(fast_downward_search_config="astar(lmcut())"),
            SATISFICING: Engine}


_readers: dict[int, object] = {}


def _plan_reader(environment):
    with _lock:
        if id(environment) not in _readers:
            from unified_planning.io import PDDLReader

            _readers[id(environment)] = PDDLReader(environment)
        return _readers[id(environment)]


_classes: dict[str, Callable[[], object]] = {}
_lock = threading.Lock()


def _planner(name: str):
    """A fresh engine per call: UP's PDDL engines keep per-call state (writer, process), so one
    instance must not serve two threads."""
    with _lock:
        if not _classes:
            _classes.update(_engine_classes())
    if name not in _classes:
        raise PlannerUnavailable(f"unknown engine {name!r}; known: {', '.join(_classes)}")
    engine = _classes[name]()
    engine.skip_checks = True  # the compiler only builds what Fast Downward supports
    return engine


def load() -> None:
    """Import unified-planning and the engines now (seconds, once per process), so that the
    first plan's timing is the plan's; raises PlannerUnavailable when they are missing."""
    with _lock:
        if not _classes:
            _classes.update(_engine_classes())
    import unified_planning.shortcuts  # noqa: F401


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
        # A* with LM-cut is optimal for the action costs even though the class reports satisficing
        return _decode(compiled, result.plan), "SOLVED_OPTIMALLY" if engine == OPTIMAL else status.name
    if status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
        return None, status.name
    if status == S.TIMEOUT:
        return "timeout", status.name
    log = " ".join(m.message for m in result.log_messages or [])[-300:]
    raise PlannerError(f"{engine} ended with {status.name}: {log}")


def _cpu_s() -> float:
    """CPU seconds of this process and of its finished children (Fast Downward's processes):
    the cost of a call independent of how busy the machine is (process-wide: all threads)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def solve(compiled: Compiled, *, timeout_s: float = DEFAULT_TIMEOUT_S, engine: str = OPTIMAL) -> Solution:
    """Plan for the compiled problem; falls back to the satisficing engine on a timeout."""
    t0, c0 = time.perf_counter(), _cpu_s()
    steps, status = _run(compiled, engine, timeout_s)
    used = engine
    if steps == "timeout" and engine != SATISFICING:
        used = SATISFICING
        steps, status = _run(compiled, SATISFICING, timeout_s)
    if steps == "timeout":
        raise PlannerError(f"no plan within {timeout_s:.0f} s")
    return Solution(steps, used, status, (time.perf_counter() - t0) * 1e3,  # type: ignore[arg-type]
                    (_cpu_s() - c0) * 1e3)
