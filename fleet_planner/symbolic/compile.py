"""Compile a WorldState and a GoalSet into a unified-planning problem.

The encoding is logistics-like: an object rests at a position (`o_at`), is held by a manipulator
(`holding`), or rides on a carrier (`on`) and is then wherever the carrier is. Lifted schemas
over typed robots, objects, positions and small counts keep the file small; Fast Downward's
translator grounds them. Only the goal objects (and anything a robot already holds), the robots
of the chosen team (choose_team) and, for mobile robots, the relevant positions are modelled:
the translator's work and the search grow quickly with interchangeable robots and positions.

The planner uses a sound subset of what the world model allows, in MultiPlan+ style:
- a carrier carries only what a manipulator placed onto it (it never loads itself, even though
  the lenient world model would let it take an object resting where it stands);
- the carriers on each position are counted: an object is placed onto a carrier only where it
  stands alone (the world model then puts it on that carrier) and put down on a bare position
  only where no carrier stands; carriers outside the team stay where they are and nothing is
  placed at their positions;
- a mobile manipulator carries by holding (moveto names what it holds).

Action costs favour the usual MultiPlan+ plans: each robot used costs ROBOT_COST once (fewest
robots), each move MOVE_COST (one more onto an occupied position, so a carrier waits on a free
spot of the arm's workspace), picks, places and skills a little.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field

from protocol.site import GROUND_KINDS, GROUND_WORKSPACE

from ..world import RobotInfo, WorldState
from .goals import GoalSet

ROBOT_COST = 20
MOVE_COST = 10
OCCUPIED_EXTRA = 1
PICK_COST = PLACE_COST = 2
SKILL_COST = 1


@dataclass(slots=True)
class Compiled:
    """The problem and the maps from its object names back to the world's names."""

    problem: object  # unified_planning.model.Problem
    names: dict[str, str] = field(default_factory=dict)  # UP object name -> world name


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def supported_skill(kinds: tuple[str, ...]) -> bool:
    """Object skills the planner can call: one object argument, optionally a position."""
    return kinds.count("object") == 1 and all(k in ("object", "position") for k in kinds)


class _Builder:
    def __init__(self, state: WorldState, goals: GoalSet, team: Iterable[str] | None = None) -> None:
        from . import upmodel as up

        self.up = up
        self.state = state
        self.goals = goals
        names = set(state.robots) if team is None else set(team)
        self.team = [r for r in state.robots.values() if r.name in names]
        self.problem = up.Problem("fleet")
        self.names: dict[str, str] = {}
        self.Robot, self.Obj, self.Pos, self.Skill, self.Count = (
            up.UserType(t) for t in ("robot", "obj", "pos", "skill", "count"))
        self.objs = self._object_list()
        self.skills = sorted({g.skill for g in goals.skills})
        self._declare_objects()
        self._declare_fluents()
        self.costs: dict[object, object] = {}

    # --- objects and fluents -----------------------------------------------------------------
    def _object_list(self) -> list[str]:
        held = [r.holding for r in self.team if r.holding]
        return list(dict.fromkeys([*self.goals.objects, *held]))

    def _add(self, name: str, typ, prefix: str):
        up_name = f"{prefix}{_safe(name)}"
        while up_name in self.names:
            up_name += "_"
        self.names[up_name] = name
        obj = self.up.Object(up_name, typ)
        self.problem.add_object(obj)
        return obj

    def _declare_objects(self) -> None:
        self.R = {r.name: self._add(r.name, self.Robot, "r_") for r in self.team}
        self.O = {n: self._add(n, self.Obj, "o_") for n in self.objs}
        self.P = {n: self._add(n, self.Pos, "p_") for n in self.state.positions()}
        self.S = {n: self._add(n, self.Skill, "s_") for n in self.skills}
        self.carriers = [self.R[r.name] for r in self.team if r.carrier]
        self.starting = Counter(r.position for r in self.team if r.carrier)
        # carriers left out of the team stay put: nothing is placed where they stand
        self.foreign_spots = {r.position for r in self.state.robots.values()
                              if r.carrier and r.name not in self.R}
        self.N = [self._add(f"n{k}", self.Count, "") for k in range(max(len(self.carriers), 1) + 1)]
        self.relevant = self._relevant_positions()

    def _relevant_positions(self) -> set[str]:
        """Where a mobile robot may need to go: the workspaces of the stationary robots (hand-off
        and skill spots), the goal targets, where the goal objects are, where robots stand. Other
        positions are all alike to a mobile robot (there are no distances), so leaving them out
        loses no plan and keeps Fast Downward's task small."""
        spots = {r.position for r in self.team}
        fixed_ws = {self.state.workspace_of(r.position) for r in self.team if r.stationary}
        spots |= {p for p in self.P if self.state.workspace_of(p) in fixed_ws}
        for g in self.goals.places:
            spots |= g.targets
        spots |= {self.state.where(o) for o in self.objs if self.state.where(o)}  # type: ignore[misc]
        return spots

    def _fluent(self, name: str, **params):
        f = self.up.Fluent(name, self.up.BoolType(), **params)
        self.problem.add_fluent(f, default_initial_value=False)
        return f

    def _declare_fluents(self) -> None:
        R, Ob, P, S = self.Robot, self.Obj, self.Pos, self.Skill
        self.r_at = self._fluent("r_at", r=R, p=P)
        self.o_at = self._fluent("o_at", o=Ob, p=P)
        self.on = self._fluent("on", o=Ob, c=R)
        self.holding = self._fluent("holding", r=R, o=Ob)
        self.free = self._fluent("free", r=R)
        self.active = self._fluent("active", r=R)
        self.ready = self._fluent("ready", o=Ob)
        self.carrier = self._fluent("carrier", r=R)
        self.mobile_other = self._fluent("mobile_other", r=R)
        self.fixed = self._fluent("fixed", r=R)
        self.mm = self._fluent("mm", r=R)  # mobile manipulator
        self.fixed_manip = self._fluent("fixed_manip", r=R)
        self.reach = self._fluent("reach", r=R, p=P)  # stationary robots: their workspace
        self.allowed = self._fluent("allowed", r=R, p=P)
        self.lift = self._fluent("lift", r=R, o=Ob)
        self.carry = self._fluent("carry", c=R, o=Ob)
        self.finished = self._fluent("finished")
        self.carriers_at = self._fluent("carriers_at", p=P, n=self.Count)  # how many stand there
        self.foreign = self._fluent("foreign", p=P)  # static: a carrier outside the team stands there
        self.pred = self._fluent("pred", n=self.Count, m=self.Count)  # static: m = n - 1
        if self.skills:
            self.done = self._fluent("done", s=S, o=Ob)
            self.has = self._fluent("has", r=R, s=S)
            self.skill_ok = self._fluent("skill_ok", s=S, o=Ob, p=P)
        self.movecost = self.up.Fluent("movecost", self.up.IntType(), p=P)
        self.problem.add_fluent(self.movecost, default_initial_value=MOVE_COST)

    # --- initial state -----------------------------------------------------------------------
    def init(self) -> None:
        for r in self.team:
            self._init_robot(r)
        occupied = {r.position for r in self.state.robots.values()}
        occupied |= {o.position for o in self.state.objects.values() if o.position}
        for p in occupied & set(self.P):
            self.problem.set_initial_value(self.movecost(self.P[p]), MOVE_COST + OCCUPIED_EXTRA)
        self._init_spots()
        gated = {o for g in self.goals.skills for o in g.gates}
        for name, obj in self.O.items():
            self._init_object(name, obj, ready=name not in gated)
        for g in self.goals.skills:
            place = self.goals.place_of(g.object)
            spots = place.targets if g.at_goal and place is not None else self.P
            for p in spots:
                self._true(self.skill_ok(self.S[g.skill], self.O[g.object], self.P[p]))

    def _init_spots(self) -> None:
        """How many carriers stand on each position (several may share one at the start)."""
        for p, obj in self.P.items():
            self._true(self.carriers_at(obj, self.N[self.starting.get(p, 0)]))
            if p in self.foreign_spots:
                self._true(self.foreign(obj))
        for k in range(1, len(self.N)):
            self._true(self.pred(self.N[k], self.N[k - 1]))

    def _true(self, fnode) -> None:
        self.problem.set_initial_value(fnode, True)

    def _init_robot(self, r: RobotInfo) -> None:
        x = self.R[r.name]
        self._true(self.r_at(x, self.P[r.position]))
        if r.holding is None:
            self._true(self.free(x))
        else:
            self._true(self.holding(x, self.O[r.holding]))
        role = (self.carrier if r.carrier else self.mm if r.manipulator else self.mobile_other) \
            if r.mobile else (self.fixed_manip if r.manipulator else None)
        if role is not None:
            self._true(role(x))
        if r.stationary:
            self._true(self.fixed(x))
            ws = self.state.workspace_of(r.position)
            for p in self.P:
                if self.state.workspace_of(p) == ws:
                    self._true(self.reach(x, self.P[p]))
        else:
            for p in self.P:
                if p in self.relevant and not (self.state.strict and r.kind in GROUND_KINDS
                                               and self.state.workspace_of(p) != GROUND_WORKSPACE):
                    self._true(self.allowed(x, self.P[p]))
        for name in self.objs:
            if self.state.objects[name].weight <= r.workload:
                self._true((self.lift if r.manipulator else self.carry)(x, self.O[name]))
        for s in self.skills:
            if s in r.skills and supported_skill(r.skills[s]):
                self._true(self.has(x, self.S[s]))

    def _init_object(self, name: str, obj, *, ready: bool) -> None:
        info = self.state.objects[name]
        if ready:
            self._true(self.ready(obj))
        if info.held_by:
            return  # holding() was set with the robot
        if info.on and info.on in self.R and self.state.robots[info.on].carrier:
            self._true(self.on(obj, self.R[info.on]))
        elif info.position:
            self._true(self.o_at(obj, self.P[info.position]))

    # --- actions -----------------------------------------------------------------------------
    def _action(self, name: str, cost: int | object, **params):
        a = self.up.InstantaneousAction(name, **params)
        self.problem.add_action(a)
        self.costs[a] = cost if not isinstance(cost, int) else self.up.Int(cost)
        return a

    def actions(self) -> None:
        up = self.up
        act = self._action("activate", ROBOT_COST, r=self.Robot)
        act.add_precondition(up.Not(self.active(act.r)))
        act.add_effect(self.active(act.r), True)
        self._moves()
        self._picks()
        self._places()
        if self.skills:
            self._skill_actions()
        self._releases()
        self._finish()

    def _moves(self) -> None:
        for role, name in ((self.carrier, "move_carrier"), (self.mm, "move_mm"),
                           (self.mobile_other, "move_other")):
            params = dict(r=self.Robot, a=self.Pos, b=self.Pos)
            if role is self.carrier:
                params.update(n=self.Count, m=self.Count, k=self.Count, j=self.Count)
            a = self._action(name, MOVE_COST, **params)
            self.costs[a] = self.movecost(a.b)
            for cond in (self.active(a.r), role(a.r), self.r_at(a.r, a.a), self.allowed(a.r, a.b),
                         self.up.Not(self.up.Equals(a.a, a.b))):
                a.add_precondition(cond)
            if role is self.carrier:
                self._carrier_count(a)
            a.add_effect(self.r_at(a.r, a.a), False)
            a.add_effect(self.r_at(a.r, a.b), True)

    def _carrier_count(self, a) -> None:
        """Count the carriers on each position (n -> m = n - 1 where it leaves, k -> j = k + 1
        where it arrives), so that placing knows whether a carrier stands there alone. Counting
        with positive facts: a `not r_at(c, p)` for every carrier makes Fast Downward's
        translator multiply the operators out (300 000 of them for four carriers)."""
        for cond in (self.carriers_at(a.a, a.n), self.pred(a.n, a.m), self.carriers_at(a.b, a.k),
                     self.pred(a.j, a.k)):
            a.add_precondition(cond)
        a.add_effect(self.carriers_at(a.a, a.n), False)
        a.add_effect(self.carriers_at(a.a, a.m), True)
        a.add_effect(self.carriers_at(a.b, a.k), False)
        a.add_effect(self.carriers_at(a.b, a.j), True)

    def _reach(self, fixed: bool, r, p):
        return (self.fixed_manip(r), self.reach(r, p)) if fixed else (self.mm(r), self.r_at(r, p))

    def _picks(self) -> None:
        for fixed in (True, False):
            tag = "fixed" if fixed else "mm"
            a = self._action(f"pick_{tag}", PICK_COST, r=self.Robot, o=self.Obj, p=self.Pos)
            self._pick_common(a, fixed)
            a.add_precondition(self.o_at(a.o, a.p))
            a.add_effect(self.o_at(a.o, a.p), False)
            b = self._action(f"pick_{tag}_on", PICK_COST, r=self.Robot, o=self.Obj, p=self.Pos,
                             c=self.Robot)
            self._pick_common(b, fixed)
            b.add_precondition(self.on(b.o, b.c))
            b.add_precondition(self.r_at(b.c, b.p))
            b.add_effect(self.on(b.o, b.c), False)

    def _pick_common(self, a, fixed: bool) -> None:
        for cond in (*self._reach(fixed, a.r, a.p), self.active(a.r), self.free(a.r),
                     self.lift(a.r, a.o), self.ready(a.o)):
            a.add_precondition(cond)
        a.add_effect(self.free(a.r), False)
        a.add_effect(self.holding(a.r, a.o), True)

    def _places(self) -> None:
        for fixed in (True, False):
            tag = "fixed" if fixed else "mm"
            a = self._action(f"place_{tag}", PLACE_COST, r=self.Robot, o=self.Obj, p=self.Pos)
            self._place_common(a, fixed)
            a.add_precondition(self.carriers_at(a.p, self.N[0]))
            a.add_precondition(self.up.Not(self.foreign(a.p)))
            a.add_effect(self.o_at(a.o, a.p), True)
            b = self._action(f"place_{tag}_on", PLACE_COST, r=self.Robot, o=self.Obj, p=self.Pos,
                             c=self.Robot)
            self._place_common(b, fixed)
            for cond in (self.carrier(b.c), self.r_at(b.c, b.p), self.carry(b.c, b.o),
                         self.carriers_at(b.p, self.N[1]), self.up.Not(self.foreign(b.p))):
                # alone there: the world model puts it on b.c
                b.add_precondition(cond)
            b.add_effect(self.on(b.o, b.c), True)

    def _place_common(self, a, fixed: bool) -> None:
        for cond in (*self._reach(fixed, a.r, a.p), self.active(a.r), self.holding(a.r, a.o)):
            a.add_precondition(cond)
        a.add_effect(self.holding(a.r, a.o), False)
        a.add_effect(self.free(a.r), True)

    def _skill_actions(self) -> None:
        R, Ob, P, S = self.Robot, self.Obj, self.Pos, self.Skill
        for fixed in (True, False):
            tag = "fixed" if fixed else "mobile"
            a = self._action(f"skill_{tag}", SKILL_COST, r=R, s=S, o=Ob, p=P)
            self._skill_common(a, fixed)
            a.add_precondition(self.o_at(a.o, a.p))
            b = self._action(f"skill_{tag}_on", SKILL_COST, r=R, s=S, o=Ob, p=P, c=R)
            self._skill_common(b, fixed)
            b.add_precondition(self.on(b.o, b.c))
            b.add_precondition(self.r_at(b.c, b.p))
        h = self._action("skill_held", SKILL_COST, r=R, s=S, o=Ob, p=P)
        for cond in (self.active(h.r), self.has(h.r, h.s), self.holding(h.r, h.o),
                     self.r_at(h.r, h.p), self.skill_ok(h.s, h.o, h.p)):
            h.add_precondition(cond)
        h.add_effect(self.done(h.s, h.o), True)

    def _skill_common(self, a, fixed: bool) -> None:
        where = (self.fixed(a.r), self.reach(a.r, a.p)) if fixed else \
            (self.up.Not(self.fixed(a.r)), self.r_at(a.r, a.p))
        for cond in (*where, self.active(a.r), self.has(a.r, a.s), self.skill_ok(a.s, a.o, a.p)):
            a.add_precondition(cond)
        a.add_effect(self.done(a.s, a.o), True)

    def _releases(self) -> None:
        """A gated object becomes ready once every skill guarding it is done."""
        for name, obj in self.O.items():
            gates = self.goals.gates_of(name)
            if not gates:
                continue
            a = self._action(f"release_{obj.name}", 0)
            for g in gates:
                a.add_precondition(self.done(self.S[g.skill], self.O[g.object]))
            a.add_effect(self.ready(obj), True)

    def _finish(self) -> None:
        up = self.up
        a = self._action("finish", 0)
        for g in self.goals.places:
            o = self.O[g.object]
            options = []
            for p in sorted(g.targets):
                options.append(self.o_at(o, self.P[p]))
                options += [up.And(self.on(o, c), self.r_at(c, self.P[p])) for c in self.carriers]
            a.add_precondition(up.Or(*options))
        for g in self.goals.skills:
            a.add_precondition(self.done(self.S[g.skill], self.O[g.object]))
        a.add_effect(self.finished, True)
        self.problem.add_goal(self.finished)

    def build(self) -> Compiled:
        self.init()
        self.actions()
        self.problem.add_quality_metric(self.up.MinimizeActionCosts(self.costs))
        return Compiled(self.problem, self.names)


def compile_problem(state: WorldState, goals: GoalSet, team: Iterable[str] | None = None) -> Compiled:
    """The planning problem for reaching `goals` from `state` with the robots in `team` (all by
    default; the others stay where they are). unified-planning must be installed."""
    return _Builder(state, goals, team).build()


def choose_team(state: WorldState, goals: GoalSet, per_role: int = 2) -> list[str]:
    """A small team to plan with first: search time grows fast with interchangeable robots.

    Keeps the `per_role` strongest stationary robots of each workspace (they add few operators;
    a site with hundreds of arms would not), every robot holding or carrying something the
    goals need, the robots with a needed object skill, and of the carriers and of the mobile
    manipulators the `per_role` able to take the most goal objects (then the strongest). The
    backend plans again with everyone when this team finds no plan."""
    objs = goals.objects
    skills = {g.skill for g in goals.skills}
    weights = [state.objects[o].weight for o in objs if o in state.objects]
    keep = {r.name for r in state.robots.values()
            if (r.holding in objs) or skills & set(r.skills)}
    by_ws: dict[str | None, list] = {}
    for r in state.robots.values():
        if r.stationary:
            by_ws.setdefault(state.workspace_of(r.position), []).append(r)
    for arms in by_ws.values():
        arms.sort(key=lambda r: (-sum(w <= r.workload for w in weights), -r.workload, r.name))
        keep |= {r.name for r in arms[:per_role]}
    keep |= {o.on for o in state.objects.values() if o.on and o.name in objs}
    for role in ("carrier", "mm"):
        pool = [r for r in state.robots.values() if r.mobile and (
            r.carrier if role == "carrier" else r.manipulator)]
        pool.sort(key=lambda r: (-sum(w <= r.workload for w in weights), -r.workload, r.name))
        keep |= {r.name for r in pool[:per_role]}
    return [n for n in state.robots if n in keep]
