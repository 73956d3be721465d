"""A complaint that asks for nothing: which skill puts the thing it is about right, or which
thing said to stand elsewhere is wanted where the trouble is.

"The wine glass has water marks all over it" asks for a polish, "there's a sticky puddle on the
dining table" for the spill there to be wiped, "the cap is far too tight" for an unscrew; "the car
on the lift squeaks. The oil can is on the bench" for the oil can at the lift. Goal inference
(infer.py) asks this only of clauses with no verb, and only where the whole task asked for nothing
else.
"""

from __future__ import annotations

from protocol import names as N

from ..world import WorldState
from . import lexicon as L
from .clauses import OBJ_MATCH, PLACE_MATCH
from .spans import ClauseView
from .words import AT_PREPS, SPILL_WORDS, is_spill

_EVERYTHING = L._w("everything everywhere all")
_SPEAKERS = L._w("my our mine ours")


def remedy(view: ClauseView, objs: list[str], state: WorldState, skills_here: set[str]
           ) -> tuple[str, list[str]] | None:
    """(skill, objects) that answer the complaint of `view`, whose objects are `objs`; None
    when the clause complains of nothing a skill fixes."""
    said = set(view.tokens)
    spills = [o for o in objs if is_spill(o)]
    # "a sticky puddle on the dining table", "knocked the OJ over on the table and now everything
    # is sticky": the spill there
    if not spills and (said & SPILL_WORDS or (said & L.DIRT_WORDS and said & _EVERYTHING)):
        named = {s.places[0].name for s in view.spans if s.place_score >= PLACE_MATCH}
        spills = [o for o in state.objects if is_spill(o)
                  and state.workspace_of(state.where(o)) in named]
    things = [o for o in objs if not is_spill(o)][:1]  # what the clause is about: its first
    if spills:
        return "wipe", spills
    if things and said & L.DIRT_WORDS:
        marks = bool(said & L.MARK_WORDS) and "polish" in skills_here
        return ("polish" if marks or "wipe" not in skills_here else "wipe"), things
    if things and said & L.TIGHT_WORDS:
        return ("unscrew" if "unscrew" in skills_here else "open"), things
    if things and "wrapped" in said:
        return "unwrap", things
    return None


def wanted_where(views: list[ClauseView], state: WorldState, requester: str | None = None
                 ) -> tuple[str, str] | None:
    """(object, place): a task that only says things ("the orchid on the bench is drooping
    and the can is still in the shed") wants the thing it says last to stand somewhere (the can,
    truly in the shed) where the trouble is: the one other workspace it names (the bench), or,
    naming none, the speaker's own ("my chips have no taste. The salt is over on the pass"), or
    where the other thing it is about stands ("the orchid looks thirsty and the can is ...")."""
    if any(v.verb is not None or v.skill for v in views):
        return None
    stands: list[tuple[str, str]] = []  # (object, the workspace the text says it is at, as it is)
    named: list[str] = []  # the other workspaces named
    for v in views:
        places = [s for s in v.spans if (s.prep in AT_PREPS or s.prep is None) and not s.person
                  and s.place_score >= PLACE_MATCH and N.is_workspace(s.places[0].name)]
        paired: set[int] = set()
        for s in v.spans:
            if s.prep is not None or s.person or s.obj_score < OBJ_MATCH:
                continue
            # the first place said after it: where the text says it stands, if it does
            at = next((p for p in places if p.index > s.index), None)
            if at is not None and state.workspace_of(state.where(s.objects[0].name)) == at.places[0].name:
                stands.append((s.objects[0].name, at.places[0].name))
                paired.add(at.index)
        named += [p.places[0].name for p in places if p.index not in paired]
    if not stands:
        return None
    thing, now = stands[-1]
    trouble = set(named) | {ws for _, ws in stands[:-1]}
    trouble.discard(now)
    if not trouble and requester is not None and any(
            v.requester or v.subject_i or _SPEAKERS & set(v.tokens) for v in views):
        return thing, requester
    if not trouble:  # "the orchid looks thirsty and the can is still in the shed": where the orchid is
        about = {s.objects[0].name for v in views for s in v.spans if s.prep is None and not s.person
                 and s.obj_score >= OBJ_MATCH} - {thing}
        trouble = {state.workspace_of(state.where(o)) for o in about} - {now, None}
    return (thing, trouble.pop()) if len(trouble) == 1 else None
