"""A record under construction: workspaces with numbered positions, objects, users, robots."""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from protocol.site import RobotCard, Site

from .catalogue import Scenario

GROUND = "ws_ground"


@dataclass
class Draft:
    scenario: Scenario
    workspaces: dict[str, list[str]] = field(default_factory=dict)  # ws_ground first
    objects: dict[str, tuple[str, int]] = field(default_factory=dict)  # obj_x -> (position, grams)
    users: dict[str, str] = field(default_factory=dict)  # user#k -> position
    robots: list[RobotCard] = field(default_factory=list)

    def site(self) -> Site:
        return Site.model_validate({
            "name": self.scenario.name,
            "workspaces": [{"name": w, "positions": ps} for w, ps in self.workspaces.items()],
            "objects": [{"name": o, "position": p, "weight": g} for o, (p, g) in self.objects.items()],
            "users": [{"name": u, "position": p} for u, p in self.users.items()],
        })

    def ws_of(self, position: str) -> str:
        return next(w for w, ps in self.workspaces.items() if position in ps)

    @property
    def places(self) -> list[str]:
        """The furniture workspaces (all but the ground)."""
        return [w for w in self.workspaces if w != GROUND]

    def single_places(self) -> list[str]:
        return [w for w in self.places if len(self.workspaces[w]) == 1]

    def furniture_positions(self) -> list[str]:
        return [p for w in self.places for p in self.workspaces[w]]

    def all_positions(self) -> list[str]:
        return [p for ps in self.workspaces.values() for p in ps]


def lay_out(rng: random.Random, scenario: Scenario) -> Draft:
    """ws_ground with 2-3 positions, then 3-4 of the scenario's places with 1-3 positions each:
    at least one with a single position (a destination a task can name without ambiguity) and
    one with several (room for a hand-off)."""
    draft = Draft(scenario)
    places = rng.sample(list(scenario.places), min(len(scenario.places), rng.randint(3, 4)))
    sizes = [rng.choice((1, 1, 2, 2, 3)) for _ in places]
    sizes[0], sizes[1] = 1, max(2, sizes[1])
    order = list(range(len(places)))
    rng.shuffle(order)
    counts = [rng.randint(2, 3)] + [sizes[i] for i in order]
    names = [GROUND] + [f"ws_{places[i]}" for i in order]
    k = 1
    for name, count in zip(names, counts, strict=True):
        draft.workspaces[name] = [f"position#{k + j}" for j in range(count)]
        k += count
    return draft


def add_object(draft: Draft, rng: random.Random, name: str, weight: int, position: str | None = None,
               ground_share: float = 0.15) -> str:
    """Put obj_<name> somewhere (a furniture position mostly, sometimes the ground)."""
    if position is None:
        pool = draft.workspaces[GROUND] if rng.random() < ground_share else draft.furniture_positions()
        position = rng.choice(pool)
    draft.objects[f"obj_{name}"] = (position, weight)
    return position


def add_users(draft: Draft, rng: random.Random, count: int) -> list[str]:
    for _ in range(count):
        name = f"user#{len(draft.users) + 1}"
        draft.users[name] = rng.choice(draft.all_positions())
    return list(draft.users)


def jitter(rng: random.Random, grams: int) -> int:
    """A catalogue weight +-20 %, in steps of 10 g (zero stays zero)."""
    if grams == 0:
        return 0
    return max(10, round(grams * rng.uniform(0.8, 1.2) / 10) * 10)
