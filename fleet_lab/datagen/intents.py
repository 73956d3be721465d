"""What a generated task asks for: objects placed, a destination chosen, goals and a phrasing."""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from . import phrasings
from .catalogue import Scenario
from .layout import Draft, add_object, add_users, jitter
from .plans import Goal

INTENT_WEIGHTS = {"deliver": 35, "deliver_two": 12, "skill": 12, "skill_then_deliver": 12,
                  "unlock_then_deliver": 12, "deliver_then_skill": 17}
SKILL_INTENTS = ("skill", "skill_then_deliver", "unlock_then_deliver", "deliver_then_skill")
IN_PLACE_SKILLS = ("wipe", "press", "unlock")  # done where the thing is, never carried


@dataclass
class Spec:
    intent: str
    goals: list[Goal]
    text: str
    primary: str  # the object the task is about (LoO removes it, LoL makes it heavy)
    skill: str | None = None
    skill_sites: list[str] = field(default_factory=list)  # positions where a skill is applied
    dest_kind: str = ""  # me, user, place, position ("" without a destination)

    @property
    def moves(self) -> list[tuple[str, str]]:
        return [(g[1], g[2]) for g in self.goals if g[0] == "at"]


def possible(intent: str, sc: Scenario) -> bool:
    movable = [s for s in sc.skills if sc.movable_skill(s) and s not in IN_PLACE_SKILLS]
    if intent in ("skill_then_deliver", "deliver_then_skill"):
        return bool(movable)
    if intent == "unlock_then_deliver":
        return "unlock" in sc.skills and not sc.movable_skill("unlock")
    if intent == "skill":
        return bool(sc.skills)
    return len(sc.objects) >= 2


def _plain_objects(sc: Scenario) -> list[str]:
    skilled = set(sc.skills.values())
    return [o for o in sc.objects if o not in skilled] or list(sc.objects)


def _destination(draft: Draft, rng: random.Random, src: str, kinds: tuple[str, ...]) -> tuple[str, str, str]:
    """(kind, name, position): 'me' (the only user), 'user', 'place' (a one-position place) or
    'position'; never the source position, and never the source's place for 'place'."""
    kind = rng.choice(kinds)
    choices = [p for p in draft.all_positions() if p != src]
    if kind in ("me", "user"):
        if not draft.users:
            for _ in range(1 if kind == "me" else rng.randint(1, 2)):
                draft.users[f"user#{len(draft.users) + 1}"] = rng.choice(choices)
        if kind == "me" and len(draft.users) > 1:
            kind = "user"
        users = [u for u, p in draft.users.items() if p != src]
        if users:
            user = rng.choice(users)
            return kind, user, draft.users[user]
        kind = "position"
    if kind == "place":
        places = [w for w in draft.single_places() if w != draft.ws_of(src)]
        if places:
            place = rng.choice(places)
            return kind, place, draft.workspaces[place][0]
    position = rng.choice(choices)
    return "position", position, position


def _fields(draft: Draft, dest: tuple[str, str, str]) -> dict[str, str]:
    kind, name, position = dest
    return {"dest_kind": kind, "dest": name, "place": draft.ws_of(position)}


def _place(draft: Draft, rng: random.Random, name: str, grams: int, **kw) -> tuple[str, str]:
    position = add_object(draft, rng, name, jitter(rng, grams), **kw)
    return f"obj_{name}", position


DEST_KINDS = ("me", "me", "user", "place", "place", "position")


def deliver(draft: Draft, rng: random.Random, obj: str | None = None, grams: int | None = None) -> Spec:
    sc = draft.scenario
    obj = obj or rng.choice(_plain_objects(sc))
    name, src = _place(draft, rng, obj, sc.objects[obj] if grams is None else grams)
    dest = _destination(draft, rng, src, DEST_KINDS)
    text = phrasings.render("deliver", rng, obj=name, src=draft.ws_of(src), **_fields(draft, dest))
    return Spec("deliver", [("at", name, dest[2])], text, name, dest_kind=dest[0])


def deliver_two(draft: Draft, rng: random.Random) -> Spec:
    sc = draft.scenario
    first, second = rng.sample(_plain_objects(sc) if len(_plain_objects(sc)) >= 2 else list(sc.objects), 2)
    a, src = _place(draft, rng, first, sc.objects[first])
    b, _ = _place(draft, rng, second, sc.objects[second])
    dest = _destination(draft, rng, src, ("me", "user", "place", "place"))
    if dest[2] == draft.objects[b][0]:  # already there: move it elsewhere so both have to travel
        draft.objects[b] = (src, draft.objects[b][1])
    text = phrasings.render("deliver_two", rng, obj=a, obj2=b, src=draft.ws_of(src), **_fields(draft, dest))
    return Spec("deliver_two", [("at", a, dest[2]), ("at", b, dest[2])], text, a, dest_kind=dest[0])


def _skilled(draft: Draft, rng: random.Random, skill: str) -> tuple[str, str]:
    sc = draft.scenario
    return _place(draft, rng, sc.skills[skill], sc.target_weight(skill), ground_share=0.1)


def skill(draft: Draft, rng: random.Random) -> Spec:
    k = rng.choice(list(draft.scenario.skills))
    name, where = _skilled(draft, rng, k)
    text = phrasings.render("skill", rng, obj=name, src=draft.ws_of(where), skill=k)
    return Spec("skill", [("skill", k, name)], text, name, k, [where])


def _movable_skill(draft: Draft, rng: random.Random) -> str:
    sc = draft.scenario
    return rng.choice([s for s in sc.skills if sc.movable_skill(s) and s not in IN_PLACE_SKILLS])


def skill_then_deliver(draft: Draft, rng: random.Random) -> Spec:
    k = _movable_skill(draft, rng)
    name, src = _skilled(draft, rng, k)
    dest = _destination(draft, rng, src, DEST_KINDS)
    text = phrasings.render("skill_then_deliver", rng, obj=name, src=draft.ws_of(src), skill=k,
                            **_fields(draft, dest))
    return Spec("skill_then_deliver", [("skill", k, name), ("at", name, dest[2])], text, name, k, [src],
                dest[0])


def deliver_then_skill(draft: Draft, rng: random.Random) -> Spec:
    k = _movable_skill(draft, rng)
    name, src = _skilled(draft, rng, k)
    dest = _destination(draft, rng, src, ("me", "user", "place", "place", "position"))
    text = phrasings.render("deliver_then_skill", rng, obj=name, src=draft.ws_of(src), skill=k,
                            **_fields(draft, dest))
    return Spec("deliver_then_skill", [("at", name, dest[2]), ("skill", k, name)], text, name, k,
                [dest[2]], dest[0])


def unlock_then_deliver(draft: Draft, rng: random.Random) -> Spec:
    sc = draft.scenario
    lock, where = _place(draft, rng, sc.skills["unlock"], sc.target_weight("unlock"),
                         position=rng.choice(draft.furniture_positions()))
    content = rng.choice(_plain_objects(sc))
    name, src = _place(draft, rng, content, sc.objects[content], position=where)
    dest = _destination(draft, rng, src, DEST_KINDS)
    text = phrasings.render("unlock_then_deliver", rng, obj=name, lock=lock, src=draft.ws_of(src),
                            **_fields(draft, dest))
    return Spec("unlock_then_deliver", [("skill", "unlock", lock), ("at", name, dest[2])], text, name,
                "unlock", [where], dest[0])


BUILDERS = {"deliver": deliver, "deliver_two": deliver_two, "skill": skill,
            "skill_then_deliver": skill_then_deliver, "unlock_then_deliver": unlock_then_deliver,
            "deliver_then_skill": deliver_then_skill}


def add_distractors(draft: Draft, rng: random.Random, count: int) -> None:
    """Other things lying around (never the task's objects)."""
    sc = draft.scenario
    spare = [o for o in sc.objects if f"obj_{o}" not in draft.objects]
    for obj in rng.sample(spare, min(count, len(spare))):
        _place(draft, rng, obj, sc.objects[obj])


def extra_users(draft: Draft, rng: random.Random, spec: Spec) -> None:
    """Sometimes a bystander: only where no phrasing says 'me' (that needs a single user)."""
    if spec.dest_kind != "me" and rng.random() < 0.3:
        add_users(draft, rng, 1)
