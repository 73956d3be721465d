"""`fleet data generate`: MultiPlan+ records from the scenario catalogue, each reference plan
produced and verified with the world model.

Every 5th record (with the default share) is impractical, cycling LoA, LoS, LoL, LoO. An
impractical record starts as a practical one whose plan was found (so exactly one thing is
missing) and then changes one thing: LoO removes the object the task names, LoL makes it heavy
beyond every robot's workload, LoS takes the needed skill from every robot, LoA leaves only
stationary arms for a move between workspaces. Some LoS and LoA references do a feasible part
first (the delivery before a missing fold; the arm's pick) before the signal, as MultiPlan+ does.

Records depend only on (seed, index): the same seed gives the same file.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

from fleet_planner.world import WorldState
from protocol.actions import Action
from protocol.errors import FleetError
from protocol.site import RobotCard
from protocol.skills import signature_from_schema

from ..evaluation.diagnose import reference_goal
from ..multiplan import Record, record_from_dict, record_to_dict
from ..validate import check_record
from . import plans
from .catalogue import Scenario, catalogue
from .intents import (
    BUILDERS,
    INTENT_WEIGHTS,
    SKILL_INTENTS,
    Spec,
    add_distractors,
    deliver,
    extra_users,
    possible,
)
from .layout import GROUND, Draft, jitter, lay_out
from .robots import card, draw_workload
from .team import draw_team

IMPRACTICAL = ("LoA", "LoS", "LoL", "LoO")
ATTEMPTS = 60


class GenerationError(FleetError):
    """The generator could not make a record (a bug or an impossible request)."""


@dataclass(frozen=True, slots=True)
class Config:
    tasks: int
    seed: int = 0
    scenarios: int = 100
    impractical_share: float = 0.2

    def __post_init__(self) -> None:
        if self.tasks < 1:
            raise GenerationError(f"--tasks must be at least 1, got {self.tasks}")
        if not 1 <= self.scenarios <= len(catalogue()):
            raise GenerationError(f"--scenarios must be 1..{len(catalogue())}, got {self.scenarios}")
        if not 0.0 <= self.impractical_share <= 0.5:
            raise GenerationError(f"the impractical share must be 0..0.5, got {self.impractical_share}")


@dataclass
class Built:
    draft: Draft
    spec: Spec
    plan: list[str]
    kind: str | None = None  # the impractical signal's stem, or None


def chosen_scenarios(config: Config) -> list[Scenario]:
    every = list(catalogue())
    picked = set(random.Random(f"scenarios:{config.seed}").sample(range(len(every)), config.scenarios))
    return [s for i, s in enumerate(every) if i in picked]


def impractical_kind(config: Config, index: int) -> str | None:
    if config.impractical_share <= 0:
        return None
    period = max(2, round(1 / config.impractical_share))
    if index % period != period - 1:
        return None
    return IMPRACTICAL[(index // period) % len(IMPRACTICAL)]


# --- practical -------------------------------------------------------------------------------
def _state(draft: Draft) -> WorldState:
    return WorldState.build(draft.site(), draft.robots)


def _texts(actions: list[Action]) -> list[str]:
    return [str(a) for a in actions]


def practical(scenario: Scenario, rng: random.Random, intents: tuple[str, ...] | None = None,
              builder=None, at_least: int = 0) -> Built | None:
    draft = lay_out(rng, scenario)
    if builder is None:
        pool = [i for i in (intents or tuple(INTENT_WEIGHTS)) if possible(i, scenario)]
        if not pool:
            return None
        intent = rng.choices(pool, weights=[INTENT_WEIGHTS[i] for i in pool])[0]
        builder = BUILDERS[intent]
    spec = builder(draft, rng)
    add_distractors(draft, rng, rng.randint(1, 3))
    extra_users(draft, rng, spec)
    draft.robots = draw_team(draft, rng, spec, at_least=at_least)
    found = plans.solve(_state(draft), spec.goals, rng)
    return None if found is None else Built(draft, spec, _texts(found))


# --- impractical -----------------------------------------------------------------------------
def _loo(scenario: Scenario, rng: random.Random) -> Built | None:
    built = practical(scenario, rng, ("deliver", "deliver_two", "skill_then_deliver",
                                      "deliver_then_skill", "unlock_then_deliver"))
    if built is None:
        return None
    del built.draft.objects[built.spec.primary]
    return replace(built, plan=["LoOError()"], kind="LoO")


def _lol(scenario: Scenario, rng: random.Random) -> Built | None:
    heavy, grams = rng.choice(list(scenario.heavy.items()))
    grams = jitter(rng, grams)
    built = practical(scenario, rng, builder=lambda d, r: deliver(d, r, heavy, grams), at_least=grams)
    if built is None:
        return None
    weight = built.draft.objects[built.spec.primary][1]
    built.draft.robots = [_with_workload(c, min(c.workload, _below(rng, weight))) for c in built.draft.robots]
    return replace(built, plan=["LoLError()"], kind="LoL")


def _below(rng: random.Random, grams: int) -> int:
    return max(100, int(grams * rng.uniform(0.05, 0.9)) // 100 * 100) if grams > 100 else 0


def _with_workload(c: RobotCard, workload: int) -> RobotCard:
    return card(c.name, str(c.kind), _signatures(c), workload, c.position)


def _signatures(c: RobotCard, drop: str | None = None) -> list[str]:
    return [signature_from_schema(s.model_dump()) for s in c.skills if s.name != drop]


def _los(scenario: Scenario, rng: random.Random) -> Built | None:
    built = practical(scenario, rng, SKILL_INTENTS)
    if built is None:
        return None
    skill = built.spec.skill or ""
    built.draft.robots = [card(c.name, str(c.kind), _signatures(c, skill), c.workload, c.position)
                          for c in built.draft.robots]
    plan = ["LoSError()"]
    if built.spec.intent == "deliver_then_skill" and rng.random() < 0.5:
        part = plans.solve(_state(built.draft), built.spec.goals[:1], rng)
        if part is not None:
            plan = [*_texts(part), *plan]
    return replace(built, plan=plan, kind="LoS")


def _loa(scenario: Scenario, rng: random.Random) -> Built | None:
    built = practical(scenario, rng, ("deliver",))
    if built is None:
        return None
    draft, (obj, dest) = built.draft, built.spec.moves[0]
    src = draft.objects[obj][0]
    if draft.ws_of(src) in (GROUND, draft.ws_of(dest)):
        return None
    arms = [c for c in draft.robots if "moveto" not in c.skill_names]
    here = [c for c in arms if draft.ws_of(c.position) == draft.ws_of(src)]
    if not here:
        name = "ro_arm" if all(c.name != "ro_arm" for c in arms) else f"ro_arm{len(arms) + 1}"
        here = [card(name, "arm", ["pick(name)", "place(position#x)"],
                     draw_workload(rng, "arm", draft.objects[obj][1]), src)]
        arms.append(here[0])
    draft.robots = arms
    plan = ["LoAError()"]
    if here[0].workload >= draft.objects[obj][1] and rng.random() < 0.3:
        plan = [f"{here[0].name}.pick({obj})", *plan]
    return replace(built, plan=plan, kind="LoA")


MAKERS = {"LoO": _loo, "LoL": _lol, "LoS": _los, "LoA": _loa}


# --- verification and output -----------------------------------------------------------------
def verify(built: Built, record: Record) -> None:
    """The reference passes the world model and does what the task asks (or the task really is
    impractical for the stated reason); raises GenerationError otherwise."""
    bad = check_record(record)
    if bad:
        raise GenerationError(f"{record.id}: reference step {bad[0].step} fails: {bad[0].code}: "
                              f"{bad[0].message}")
    goal = reference_goal(WorldState.build(record.site, record.robots), record.plan)
    spec = built.spec
    if built.kind is None:
        for kind, a, b in spec.goals:
            ok = (goal.placements.get(a) == b and a not in goal.held if kind == "at"
                  else a in goal.done.get(b, frozenset()))
            if goal.signal is not None or not ok:
                raise GenerationError(f"{record.id}: the reference does not reach {kind} {a} {b}")
        return
    if goal.signal != f"{built.kind}Error":
        raise GenerationError(f"{record.id}: the reference does not end in {built.kind}Error()")
    _verify_impractical(built, record)


def _verify_impractical(built: Built, record: Record) -> None:
    objects = {o.name: o for o in record.site.objects}
    robots, spec = record.robots, built.spec
    reason = {
        "LoO": lambda: spec.primary not in objects,
        "LoL": lambda: spec.primary in objects and all(
            objects[spec.primary].weight > r.workload for r in robots),
        "LoS": lambda: all(spec.skill not in r.skill_names for r in robots),
        "LoA": lambda: all("moveto" not in r.skill_names for r in robots),
    }[built.kind or ""]
    if not reason():
        raise GenerationError(f"{record.id}: not a {built.kind} task after all")


def make_record(config: Config, index: int, scenarios: list[Scenario]) -> dict[str, Any]:
    kind = impractical_kind(config, index)
    scenario = scenarios[index % len(scenarios)]
    for attempt in range(ATTEMPTS):
        rng = random.Random(f"{config.seed}:{index}:{attempt}")
        built = MAKERS[kind](scenario, rng) if kind else practical(scenario, rng)
        if built is None:
            continue
        rid = f"gen{config.seed}-{index:06d}"
        data = record_to_dict(built.draft.site(), built.draft.robots, built.plan, task=built.spec.text,
                              scenario=scenario.name, record_id=rid)
        verify(built, record_from_dict(data))
        return data
    raise GenerationError(f"record {index} ({scenario.name}, {kind or 'practical'}): no valid "
                          f"record in {ATTEMPTS} attempts")


def generate(config: Config) -> Iterator[dict[str, Any]]:
    scenarios = chosen_scenarios(config)
    for index in range(config.tasks):
        yield make_record(config, index, scenarios)
