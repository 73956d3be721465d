"""Robot kinds as the generator draws them: skills, workload ranges, where they may start."""

from __future__ import annotations

import random
from dataclasses import dataclass

from protocol.site import RobotCard

MOVE, PICK, PLACE = "moveto(name, position#x)", "pick(name)", "place(position#x)"


@dataclass(frozen=True, slots=True)
class Kind:
    name: str
    base: tuple[str, ...]  # skill signatures every robot of the kind has
    workload: tuple[int, int]  # grams, drawn in steps of 100
    extra_skills: tuple[int, int]  # how many object skills it may have on top
    stationary: bool = False


KINDS = {
    "arm": Kind("arm", (PICK, PLACE), (500, 6000), (0, 2), stationary=True),
    "drone": Kind("drone", (MOVE,), (200, 2500), (0, 0)),
    "dog": Kind("dog", (MOVE,), (2000, 15000), (0, 0)),
    "car": Kind("car", (MOVE,), (5000, 40000), (0, 0)),
    "carwitharm": Kind("carwitharm", (MOVE, PICK, PLACE), (1000, 10000), (0, 2)),
    "human": Kind("human", (MOVE, PICK, PLACE), (8000, 25000), (2, 4)),
    "forklift": Kind("forklift", (MOVE,), (50000, 1000000), (0, 0)),
}
CARRIERS = ("drone", "dog", "car", "forklift")
MOBILE_MANIPULATORS = ("carwitharm", "human")
# How often each kind is drawn as a helper or a distractor (forklifts and humans are rarer).
DRAW_WEIGHTS = {"arm": 5, "drone": 4, "dog": 3, "car": 2, "carwitharm": 3, "human": 1, "forklift": 1}
OBJECT_SKILLS = ("polish", "unlock", "unscrew", "unwrap", "foldsheet", "wipe", "open", "press")


def draw_workload(rng: random.Random, kind: str, at_least: int = 0) -> int:
    low, high = KINDS[kind].workload
    low = max(low, at_least)
    high = max(high, low)
    return rng.randrange(low // 100, high // 100 + 1) * 100 if high > low else low


def skills_for(rng: random.Random, kind: str, need: tuple[str, ...] = (),
               avoid: tuple[str, ...] = ()) -> list[str]:
    """Signatures in MultiPlan+ order: base skills, with object skills before place."""
    k = KINDS[kind]
    extra = [s for s in need if s not in avoid]
    if k.extra_skills[1]:
        pool = [s for s in OBJECT_SKILLS if s not in extra and s not in avoid]
        extra += rng.sample(pool, rng.randint(*k.extra_skills))
    signatures = list(k.base)
    at = signatures.index(PLACE) if PLACE in signatures else len(signatures)
    signatures[at:at] = [f"{s}(name)" for s in extra]
    return signatures


def card(name: str, kind: str, skills: list[str], workload: int, position: str) -> RobotCard:
    return RobotCard(name=name, kind=kind, skills=skills, workload=workload, position=position,
                     software_version="multiplan", driver="kinematic")


def robot_names(kinds: list[str]) -> list[str]:
    """ro_arm, ro_arm2, ...: MultiPlan+ names carry the kind."""
    seen: dict[str, int] = {}
    out = []
    for kind in kinds:
        seen[kind] = seen.get(kind, 0) + 1
        out.append(f"ro_{kind}" if seen[kind] == 1 else f"ro_{kind}{seen[kind]}")
    return out
