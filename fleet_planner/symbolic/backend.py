"""The `symbolic` backend: ground the task, check feasibility, plan with Fast Downward, serve steps.

start() grounds the task text to goals (or takes the mission's structured goals as they are).
Each propose() then answers, in this order:
- an impractical signal (LoO/LoA/LoS/LoL, with the reason) when feasibility says so;
- endPlanning() once the goals hold in the world state;
- the next step of the current plan, when what the plan depends on (its robots, the goal
  objects) is as that step expects (after a failed execution that is the same step again: a
  retry; other missions sharing the world may change everything else);
- otherwise a fresh plan from the world as it is now (a robot left or was taken by another
  mission, a step had an effect the plan did not expect, a proposal was rejected), and its first
  step. Each plan is made with a small team first, then with the whole fleet.

A solver that fails (for instance both engines time out) raises PlannerError out of propose():
the loop's caller ends the mission as failed, and no signal is made up.

Every emitted action was checked against the world model while the plan was expanded, so the
loop never has to reject one unless the fleet changed in between.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Any

from protocol import names as N
from protocol.actions import END, LOA, Action, signal

from ..loop import Environment, Mission, PlanningContext, Proposal
from ..world import WorldState
from .compile import choose_team, compile_problem
from .embeddings import Embedder, LexicalEmbedder, default_embedder
from .feasibility import Feasibility, assess
from .goals import GoalSet, from_specs
from .grounding import Grounding, ground
from .solve import DEFAULT_TIMEOUT_S, OPTIMAL, Solution, Step, load, solve

log = logging.getLogger(__name__)

# unified-planning keeps one global environment (types, expressions) that concurrent missions'
# threads corrupt when they compile at once: one problem is compiled and solved at a time.
_PLANNING = threading.Lock()


@dataclass(slots=True)
class PlannedStep:
    action: Action
    before: WorldState  # the state this step was planned for


def view(state: WorldState, robots: frozenset[str], objects: frozenset[str]) -> tuple:
    """What a plan depends on: its robots (where they are, what they hold, what they can do) and
    the goal objects. Other missions sharing the world may change anything else; the loop still
    checks every step against the whole world model."""
    rs = tuple((n, r.position, r.holding, r.workload, tuple(r.skills)) if (r := state.robots.get(n))
               else (n,) for n in sorted(robots))
    os = tuple((n, o.position, o.held_by, o.on, o.done) if (o := state.objects.get(n)) else (n,)
               for n in sorted(objects))
    return rs, os


@dataclass(slots=True)
class PlanStats:
    """One call of the planner: what it cost and what it gave."""

    compile_ms: float
    solve_ms: float
    engine: str
    status: str
    steps: int
    complete: bool  # the expanded plan reaches the goals in the world model
    cpu_ms: float = 0.0  # CPU of the solver call, Fast Downward's processes included

    @property
    def total_ms(self) -> float:
        return self.compile_ms + self.solve_ms


def step_action(step: Step, state: WorldState, goals: GoalSet) -> Action | None:
    """The world action for one solver step (None for bookkeeping steps: activate, release...)."""
    kind, a = step.schema.split("_", 1)[0], step.args
    if kind == "move":
        return Action(a["r"], "moveto", (_cargo(state, a["r"], goals), a["b"]))
    if kind == "pick":
        return Action(a["r"], "pick", (a["o"],))
    if kind == "place":
        return Action(a["r"], "place", (a["p"],))
    if kind == "skill":
        kinds = state.robots[a["r"]].skills[a["s"]]
        args = tuple(a["o"] if k == "object" else state.where(a["o"]) or "" for k in kinds)
        return Action(a["r"], a["s"], args)
    return None


def _cargo(state: WorldState, robot: str, goals: GoalSet) -> str:
    """What a move names as carried: what the robot holds, else what rides on it (goal objects
    first), else none -- MultiPlan+ writes `ro_drone.moveto(obj_x, position#2)`."""
    held = state.robots[robot].holding
    if held:
        return held
    riding = [o.name for o in state.objects.values() if o.on == robot and o.held_by is None]
    wanted = [o for o in riding if o in goals.objects]
    return (wanted or riding or [N.NONE])[0]


def _runs(state: WorldState, actions: list[Action]) -> WorldState | None:
    for act in actions:
        verdict, state = state.step(act)
        if not verdict:
            return None
    return state


def carrier_first(actions: list[Action], state: WorldState) -> list[Action]:
    """MultiPlan+ order for a hand-off: the carrier sets off before the arm picks. Swaps an empty
    carrier move ahead of another robot's pick whenever the plan stays valid with the same end."""
    end = _runs(state, actions)
    out = list(actions)
    changed = True
    while changed:
        changed = False
        for i in range(1, len(out)):
            a, b = out[i - 1], out[i]
            if (a.skill == "pick" and b.skill == "moveto" and b.args[0] == N.NONE
                    and a.robot != b.robot and state.robots[b.robot].carrier):  # type: ignore[index]
                trial = [*out[:i - 1], b, a, *out[i + 1:]]
                if end is not None and _runs(state, trial) == end:
                    out, changed = trial, True
    return out


def expand(steps: list[Step], state: WorldState,
           goals: GoalSet) -> tuple[list[PlannedStep], WorldState, bool]:
    """Solver steps -> checked world actions, each with the state it applies to.

    Stops at the first action the world model rejects (a planner/world mismatch, logged): the
    valid prefix is served and the backend replans from where it leads."""
    actions: list[Action] = []
    sim = state
    for step in steps:
        act = step_action(step, sim, goals)
        if act is not None:
            actions.append(act)
            sim = sim.step(act)[1]
    out: list[PlannedStep] = []
    for act in carrier_first(actions, state):
        verdict, after = state.step(act)
        if not verdict:
            log.warning("symbolic plan step %s rejected by the world model (%s: %s); replanning "
                        "from there", act, verdict.code, verdict.message)
            return out, state, False
        out.append(PlannedStep(act, state))
        state = after
    return out, state, goals.satisfied(state)


@dataclass
class SymbolicBackend:
    """loop.Backend that plans with unified-planning + Fast Downward (the offline default)."""

    embedder: Embedder | str | None = None  # None: the process-wide MiniLM; "lexical": no model
    engine: str = OPTIMAL
    timeout_s: float = DEFAULT_TIMEOUT_S
    name: str = "symbolic"
    grounding: Grounding | None = field(default=None, init=False)
    stats: list[PlanStats] = field(default_factory=list, init=False)
    _plan: list[PlannedStep] = field(default_factory=list, init=False, repr=False)
    _cursor: int = field(default=0, init=False, repr=False)
    _announced: bool = field(default=False, init=False, repr=False)
    _answer: int | None = field(default=None, init=False, repr=False)  # the operator's choice

    def __post_init__(self) -> None:
        if isinstance(self.embedder, str):  # from a spec: symbolic,embedder=lexical
            if self.embedder != "lexical":
                raise ValueError(f"embedder {self.embedder!r}: only 'lexical' may be named")
            self.embedder = LexicalEmbedder()

    @property
    def goals(self) -> GoalSet:
        return self.grounding.goals if self.grounding is not None else GoalSet()

    def warm_up(self) -> None:
        """Load what the first mission would otherwise wait for (MiniLM: seconds; the planning
        engines: seconds); a long-running service calls this once at start-up."""
        load()
        (self.embedder or default_embedder()).similarity(["warm up"], ["ready"])

    def answer(self, choice: int) -> str:
        """The operator's choice among the grounding's goal sets (1-based; from another thread:
        applied at the next proposal, which replans for it)."""
        choices = self.grounding.choices if self.grounding is not None else []
        if not 1 <= choice <= len(choices):
            return f"no choice {choice}: the question had {len(choices)}"
        self._answer = choice
        return f"goals set to {', '.join(choices[choice - 1])}"

    def _apply_answer(self, state: WorldState, requester: str | None) -> None:
        choice, self._answer = self._answer, None
        if choice is None or self.grounding is None:
            return
        self.grounding.take(choice - 1, state, requester, "the operator")
        self._plan, self._cursor = [], 0

    def start(self, mission: Mission, env: Environment) -> None:
        self.grounding = self._ground(mission, env.state)
        self.stats = []
        self._plan, self._cursor, self._announced = [], 0, False

    def _ground(self, mission: Mission, state: WorldState) -> Grounding:
        if mission.goals:
            t0 = time.perf_counter()
            goals = from_specs(mission.goals, state, mission.requester)
            return Grounding(mission.task, goals, notes=["structured goals given: grounding skipped"],
                             embedder="none", ms=(time.perf_counter() - t0) * 1e3)
        return ground(mission.task, state, requester=mission.requester, embedder=self.embedder)

    def propose(self, ctx: PlanningContext) -> Proposal:
        if self.grounding is None:
            self.start(ctx.mission, ctx.env)
        meta: dict[str, Any] = {}
        if not self._announced:
            meta["grounding"] = self.grounding.to_dict()  # type: ignore[union-attr]
            if self.grounding.ask:  # type: ignore[union-attr]
                meta["question"] = question(self.grounding)  # type: ignore[arg-type]
            self._announced = True
        state = ctx.env.state
        self._apply_answer(state, ctx.mission.requester)
        if self.goals.satisfied(state) and not self.goals.missing and not self.goals.actions:
            if not ctx.memory:  # never a silent success: say why nothing was done
                meta["reason"] = already(self.grounding)
                return Proposal(f"{END}({meta['reason']})", signal(END), meta)
            return Proposal(f"{END}()", signal(END), meta)
        verdict = assess(state, self.goals)
        if not verdict.ok:
            return _signal(verdict, meta)
        if ctx.rejected:
            self._plan = []
        nxt = self._from_plan(state)
        if nxt is None:
            nxt = self._replan(state, meta)
        if nxt is None:
            return _signal(Feasibility(LOA, "the planner found no plan with the robots alive "
                                            f"({', '.join(state.robots)})"), meta)
        meta.update(plan_step=self._cursor, plan_len=len(self._plan))
        return Proposal(str(nxt), nxt, meta)

    def plan_ahead(self) -> list[Action]:
        """The rest of the current plan, from the step just proposed (that one first): what the
        loop reserves and, in parallel mode, dispatches along its dependency graph. Empty when
        the last proposal was no plan step (a signal)."""
        if not 0 < self._cursor <= len(self._plan):
            return []
        return [p.action for p in self._plan[self._cursor - 1:]]

    def _from_plan(self, state: WorldState) -> Action | None:
        """The planned step for the world as it is now (the next one, or the last one again
        after it failed); None when the world is not what the plan expected."""
        robots = frozenset(p.action.robot for p in self._plan if p.action.robot)
        objects = frozenset(self.goals.objects) | {r.holding for n in robots
                                                   if (r := state.robots.get(n)) and r.holding}
        now = view(state, robots, objects)
        for i in range(max(self._cursor - 1, 0), len(self._plan)):
            if view(self._plan[i].before, robots, objects) == now:
                self._cursor = i + 1
                return self._plan[i].action
        return None

    def _replan(self, state: WorldState, meta: dict[str, Any]) -> Action | None:
        solution, compile_ms = self._solve(state)
        if solution.steps is None:
            self.stats.append(PlanStats(compile_ms, solution.ms, solution.engine, solution.status, 0,
                                        False, solution.cpu_ms))
            return None
        self._plan, _, complete = expand(solution.steps, state, self.goals)
        self._cursor = 0
        stats = PlanStats(compile_ms, solution.ms, solution.engine, solution.status, len(self._plan),
                          complete, solution.cpu_ms)
        self.stats.append(stats)
        meta.update(replanned=True, plan_ms=round(stats.total_ms, 1), engine=solution.engine,
                    plan=[str(p.action) for p in self._plan])
        return self._from_plan(state)

    def _solve(self, state: WorldState) -> tuple[Solution, float]:
        """Plan with a small team first, then with the whole fleet if that team cannot do it."""
        load()  # the one-off import is not part of any plan's time
        with _PLANNING:
            return self._solve_alone(state)

    def _solve_alone(self, state: WorldState) -> tuple[Solution, float]:
        team = choose_team(state, self.goals)
        solution, compile_ms = None, 0.0
        for members in (team, None) if len(team) < len(state.robots) else (None,):
            t0 = time.perf_counter()
            compiled = compile_problem(state, self.goals, members)
            compile_ms += (time.perf_counter() - t0) * 1e3
            found = solve(compiled, timeout_s=self.timeout_s, engine=self.engine)
            solution = found if solution is None else replace(
                found, ms=found.ms + solution.ms, cpu_ms=found.cpu_ms + solution.cpu_ms)
            if solution.steps is not None:
                break
        return solution, compile_ms  # type: ignore[return-value]


def question(g: Grounding) -> dict[str, Any]:
    """What the operator is asked when the goals are unsure: numbered goal sets, best first."""
    return {"prompt": f"which goals does {g.task!r} mean? (confidence {g.confidence:.2f})",
            "choices": [", ".join(c) for c in g.choices]}


def already(g: Grounding | None) -> str:
    notes = [n for n in (g.notes if g else []) if "already" in n]
    goals = ", ".join(g.goals.describe()) if g and g.goals else "no goal"
    return "the goals already hold at the start (" + ("; ".join(notes) or goals) + "): nothing to do"


def _signal(verdict: Feasibility, meta: dict[str, Any]) -> Proposal:
    meta["reason"] = verdict.reason
    return Proposal(f"{verdict.signal}({verdict.reason})", signal(verdict.signal or LOA), meta)
