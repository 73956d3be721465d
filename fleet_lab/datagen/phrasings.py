"""Several phrasings per intent. `{obj}`, `{obj2}`, `{lock}`: things; `{src}`: where the thing is;
`{dest}`: where it goes ("to me", "to user#2", "to the shelf", "to position#4"); `{verb}`,
`{verbed}`: the object skill."""

from __future__ import annotations

import random

DELIVER = {
    "me": [
        "Bring me the {obj}.",
        "Could you hand me the {obj}?",
        "I need the {obj}; please fetch it for me.",
        "Get the {obj} from the {src} to me.",
        "Please deliver the {obj} to me.",
        "Fetch the {obj} and bring it over here to me.",
    ],
    "user": [
        "Bring the {obj} to {user}.",
        "Deliver the {obj} to {user}, please.",
        "{user} needs the {obj}: take it to them.",
        "Hand the {obj} over to {user}.",
        "Take the {obj} from the {src} to {user}.",
    ],
    "place": [
        "Put the {obj} on the {place}.",
        "Move the {obj} from the {src} to the {place}.",
        "Take the {obj} over to the {place}.",
        "The {obj} belongs on the {place}; please move it there.",
        "Carry the {obj} to the {place}.",
        "Please transfer the {obj} to the {place}.",
    ],
    "position": [
        "Move the {obj} to {position}.",
        "Place the {obj} at {position} on the {place}.",
        "Put the {obj} down at {position}.",
        "Relocate the {obj} to {position}, please.",
    ],
}
SKILL = [
    "{Verb} the {obj}.",
    "Please {verb} the {obj} on the {src}.",
    "Could someone {verb} the {obj}?",
    "The {obj} needs to be {verbed}.",
    "Go and {verb} the {obj}, please.",
]
SKILL_THEN_DELIVER = [
    "{Verb} the {obj}, then bring it {dest}.",
    "First {verb} the {obj}; after that take it {dest}.",
    "Take the {obj} {dest} once it has been {verbed}.",
    "Please {verb} the {obj} and move it {dest}.",
]
UNLOCK_THEN_DELIVER = [
    "Unlock the {lock} and bring the {obj} {dest}.",
    "The {obj} is locked in with the {lock}: unlock it and take the {obj} {dest}.",
    "Open the {lock} (it is locked), then deliver the {obj} {dest}.",
    "Retrieve the {obj} from behind the {lock} and bring it {dest}.",
]
DELIVER_THEN_SKILL = [
    "Bring the {obj} {dest} and {verb} it there.",
    "Take the {obj} {dest}, then {verb} it.",
    "Move the {obj} {dest}; once it is there, {verb} it.",
    "{Verb} the {obj} after carrying it {dest}.",
]
DELIVER_TWO = [
    "Bring the {obj} and the {obj2} {dest}.",
    "Both the {obj} and the {obj2} should go {dest}.",
    "Move the {obj}, and then the {obj2}, {dest}.",
    "I want the {obj} and the {obj2} moved {dest}.",
]
VERBS = {
    "wipe": ("wipe", "wiped"), "press": ("press", "pressed"), "unlock": ("unlock", "unlocked"),
    "polish": ("polish", "polished"), "unscrew": ("unscrew", "unscrewed"),
    "unwrap": ("unwrap", "unwrapped"), "foldsheet": ("fold", "folded"), "open": ("open", "opened"),
}
TEMPLATES = {"skill": SKILL, "skill_then_deliver": SKILL_THEN_DELIVER,
             "unlock_then_deliver": UNLOCK_THEN_DELIVER, "deliver_then_skill": DELIVER_THEN_SKILL,
             "deliver_two": DELIVER_TWO}


def spoken(name: str) -> str:
    """obj_coffee_mug / ws_meeting_table / coffee_mug -> 'coffee mug'."""
    for prefix in ("obj_", "ws_"):
        name = name.removeprefix(prefix)
    return name.replace("_", " ")


def dest_phrase(kind: str, name: str) -> str:
    if kind == "me":
        return "to me"
    if kind == "place":
        return f"to the {spoken(name)}"
    return f"to {name}"  # user#k, position#k


def render(intent: str, rng: random.Random, *, obj: str, src: str, dest_kind: str | None = None,
           dest: str = "", place: str = "", obj2: str = "", lock: str = "", skill: str = "") -> str:
    """One phrasing of an intent; names are spoken ('coffee mug', 'the meeting table')."""
    if intent == "deliver":
        template = rng.choice(DELIVER[dest_kind or "place"])
    else:
        template = rng.choice(TEMPLATES[intent])
    verb, verbed = VERBS.get(skill, (skill, f"{skill}ed"))
    fields = {"obj": spoken(obj), "obj2": spoken(obj2), "lock": spoken(lock), "src": spoken(src),
              "dest": dest_phrase(dest_kind or "place", dest) if dest_kind else "",
              "place": spoken(place or (dest if dest_kind == "place" else "")),
              "user": dest, "position": dest, "verb": verb, "Verb": verb.capitalize(),
              "verbed": verbed}
    text = template.format(**fields)
    return text if text.startswith("user#") else text[0].upper() + text[1:]
