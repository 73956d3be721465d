"""Solve a compiled problem with Fast Downward (the build packaged in up-fast-downward).

Engines: `fast-downward-opt` (the default: A* with LM-cut, optimal for the action costs, which
ask for the fewest robots and moves) and `fast-downward` (LAMA-first, satisficing, no cost
guarantee; the fallback when the optimal search runs out of time). The problem is written with
unified-planning's PDDL writer and Fast Downward's driver is run directly, with the options
up-fast-downward's engine class would pass, in the call's own temporary directory (plan and
translator output included, so parallel calls never share a file). The engine class itself is
not used: importing it pulls unified_planning.engines, ConfigSpace and scipy.stats (~1 s of
every cold `fleet plan`). Most of a call's time is Fast Downward's two Python processes
(driver, translator) starting; the search itself takes milliseconds on MultiPlan+-sized tasks.

There is no pure-Python fallback: without up-fast-downward, solving raises PlannerUnavailable
with the install hint.
"""

from __future__ import annotations

import importlib.util
import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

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


ENGINE_ARGS = {  # Fast Downward's options, placed before and after the PDDL files
    OPTIMAL: ((), ("--search-options", "--search", "astar(lmcut())")),
    SATISFICING: (("--alias", "lama-first"), ()),
}
_EXIT = {10: "UNSOLVABLE_PROVEN", 11: "UNSOLVABLE_PROVEN", 12: "UNSOLVABLE_INCOMPLETELY",
         13: "UNSOLVABLE_INCOMPLETELY", 21: "TIMEOUT", 23: "TIMEOUT"}  # fast-downward.org/ExitCodes
_script: list[str] = []
_lock = threading.Lock()


def _downward() -> str:
    """The driver script packaged in up-fast-downward, found without importing the package (its
    __init__ imports unified_planning.engines, hence ConfigSpace and scipy: ~1 s per process)."""
    with _lock:
        if _script:
            return _script[0]
        spec = importlib.util.find_spec("up_fast_downward")
        script = None
        if spec is not None and spec.submodule_search_locations and importlib.util.find_spec(
                "unified_planning") is not None:
            script = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
        if script is None or not script.is_file():
            raise PlannerUnavailable(
                "the symbolic planner needs unified-planning and up-fast-downward: "
                "pip install 'fleet-controller[planning]'")
        _script.append(str(script))
        return _script[0]


def load() -> None:
    """Import the model and PDDL writer now and find Fast Downward, so that the first plan's
    timing is the plan's; raises PlannerUnavailable when they are missing."""
    _downward()
    import unified_planning.io.pddl_writer  # noqa: F401
    import unified_planning.model  # noqa: F401


def available() -> bool:
    try:
        _downward()
    except PlannerUnavailable:
        return False
    return True


def _call(cmd: list[str], cwd: str, timeout_s: float) -> tuple[int | None, str]:
    """Run Fast Downward in its own process group, so that a timeout also ends the translator
    and search processes its driver started; returns (exit code or None on timeout, output)."""
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return None, out
    return proc.returncode, out


def _decode(compiled: Compiled, writer, plan_text: str) -> list[Step]:
    """Fast Downward's plan lines, `(action arg ...)`, back to schema and world names."""
    steps = []
    for line in plan_text.splitlines():
        line = line.strip()
        if not line or line.startswith(";"):
            continue
        name, *args = line.strip("()").split()
        action = writer.get_item_named(name)
        params = [p.name for p in action.parameters]
        values = [compiled.names.get(o.name, o.name) for o in map(writer.get_item_named, args)]
        steps.append(Step(action.name, dict(zip(params, values, strict=True))))
    return steps


def _run(compiled: Compiled, engine: str, timeout_s: float):
    from unified_planning.io.pddl_writer import PDDLWriter

    if engine not in ENGINE_ARGS:
        raise PlannerUnavailable(f"unknown engine {engine!r}; known: {', '.join(ENGINE_ARGS)}")
    before, after = ENGINE_ARGS[engine]
    writer = PDDLWriter(compiled.problem, True, False)  # as up-fast-downward writes it
    with tempfile.TemporaryDirectory(prefix=f"fleet-fd-{os.getpid()}-") as tmp:
        domain, problem, plan, sas = (os.path.join(tmp, n) for n in
                                      ("domain.pddl", "problem.pddl", "plan.txt", "output.sas"))
        writer.write_domain(domain)
        writer.write_problem(problem)
        cmd = [sys.executable, _downward(), "--plan-file", plan, "--log-level", "info",
               "--sas-file", sas, *before, domain, problem, *after]
        code, out = _call(cmd, tmp, timeout_s)
        text = Path(plan).read_text(encoding="utf-8") if os.path.isfile(plan) else None
    if code is None or _EXIT.get(code) == "TIMEOUT":
        return "timeout", "TIMEOUT"
    if code in (0, 1, 2, 3):
        if text is None:
            return None, "UNSOLVABLE_INCOMPLETELY"
        # A* with LM-cut is optimal for the action costs
        status = "SOLVED_OPTIMALLY" if engine == OPTIMAL else "SOLVED_SATISFICING"
        return _decode(compiled, writer, text), status
    if code in _EXIT:
        return None, _EXIT[code]
    raise PlannerError(f"{engine} ended with exit code {code}: {out[-300:]}")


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
