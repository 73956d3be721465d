"""Draw a robot team able to do a task (the generator then makes it unable, for the impractical
subset, by changing exactly one thing)."""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from protocol.site import RobotCard

from .intents import Spec
from .layout import GROUND, Draft
from .robots import (
    CARRIERS,
    DRAW_WEIGHTS,
    KINDS,
    MOBILE_MANIPULATORS,
    card,
    draw_workload,
    robot_names,
    skills_for,
)


@dataclass
class Role:
    kind: str
    position: str
    workload: int
    need: list[str] = field(default_factory=list)


def _weight(draft: Draft, obj: str) -> int:
    return draft.objects[obj][1]


def _carrier_kind(rng: random.Random, grams: int) -> str:
    fitting = [k for k in CARRIERS if KINDS[k].workload[1] >= grams and k != "forklift"]
    return rng.choice(fitting) if fitting else "forklift"


def _mobile_team(draft: Draft, rng: random.Random, spec: Spec, heaviest: int) -> list[Role]:
    fits = heaviest <= KINDS["carwitharm"].workload[1]
    kind = rng.choices(MOBILE_MANIPULATORS, weights=(3, 1))[0] if fits else "human"
    needs = [spec.skill] if spec.skill else []
    return [Role(kind, rng.choice(draft.workspaces[GROUND]), draw_workload(rng, kind, heaviest), needs)]


def _arm_team(draft: Draft, rng: random.Random, spec: Spec) -> list[Role] | None:
    """An arm on every place where something is picked or a skill applied, a carrier per move
    between workspaces; None when the task touches the ground (arms do not stand there)."""
    lift: dict[str, int] = {}
    needs: dict[str, list[str]] = {}
    for obj, _ in spec.moves:
        ws = draft.ws_of(draft.objects[obj][0])
        lift[ws] = max(lift.get(ws, 0), _weight(draft, obj))
    for site in spec.skill_sites:
        ws = draft.ws_of(site)
        lift.setdefault(ws, 0)
        needs.setdefault(ws, []).append(spec.skill or "")
    if GROUND in lift:
        return None
    roles = [Role("arm", rng.choice(draft.workspaces[ws]), draw_workload(rng, "arm", grams),
                  needs.get(ws, [])) for ws, grams in lift.items()]
    for obj, dest in spec.moves:
        if draft.ws_of(draft.objects[obj][0]) != draft.ws_of(dest):
            kind = _carrier_kind(rng, _weight(draft, obj))
            roles.append(Role(kind, rng.choice(draft.workspaces[GROUND]),
                              draw_workload(rng, kind, _weight(draft, obj))))
    return roles


def _distractor(draft: Draft, rng: random.Random, taken: set[str]) -> Role | None:
    kind = rng.choices(list(DRAW_WEIGHTS), weights=list(DRAW_WEIGHTS.values()))[0]
    if kind == "arm":
        free = [w for w in draft.places if w not in taken]
        if not free:
            return None
        return Role(kind, rng.choice(draft.workspaces[rng.choice(free)]), draw_workload(rng, kind))
    return Role(kind, rng.choice(draft.workspaces[GROUND]), draw_workload(rng, kind))


def draw_team(draft: Draft, rng: random.Random, spec: Spec, *, lacking: str | None = None,
              at_least: int = 0) -> list[RobotCard]:
    """Robots for the task plus 0-2 distractors, in random order. `lacking`: no robot gets that
    skill; `at_least`: the capable robots can lift that much (a counterfactual for LoL)."""
    heaviest = max([at_least, *(_weight(draft, o) for o, _ in spec.moves)])
    roles = None if rng.random() < 0.35 else _arm_team(draft, rng, spec)
    if roles is None:
        roles = _mobile_team(draft, rng, spec, heaviest)
    for role in roles:
        role.workload = max(role.workload, at_least)
    taken = {draft.ws_of(r.position) for r in roles if r.kind == "arm"}
    for _ in range(rng.choice((0, 1, 1, 2))):
        extra = _distractor(draft, rng, taken)
        if extra is not None:
            roles.append(extra)
            if extra.kind == "arm":
                taken.add(draft.ws_of(extra.position))
    rng.shuffle(roles)
    avoid = (lacking,) if lacking else ()
    names = robot_names([r.kind for r in roles])
    return [card(n, r.kind, skills_for(rng, r.kind, tuple(r.need), avoid), r.workload, r.position)
            for n, r in zip(names, roles, strict=True)]
