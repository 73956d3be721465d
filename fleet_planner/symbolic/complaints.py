"""A complaint that asks for nothing: which skill puts the thing it is about right.

"The wine glass has water marks all over it" asks for a polish, "there's a sticky puddle on the
dining table" for the spill there to be wiped, "the cap is far too tight" for an unscrew. Goal
inference (infer.py) asks this only of clauses with no verb, and only where the whole task asked
for nothing else.
"""

from __future__ import annotations

from ..world import WorldState
from . import lexicon as L
from .clauses import PLACE_MATCH
from .spans import SPILL_WORDS, ClauseView, is_spill

_EVERYTHING = L._w("everything everywhere all")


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
