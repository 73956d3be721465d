"""The task read as clauses in context, before any goal is chosen (infer.py chooses): each
clause's spans scored (clauses.Scorer), then what one clause says about another.

- A phrase split or joined where together its words name a place ("move the piano backstage",
  "on the shelf of science"); an object described instead of named (descriptions.py).
- Verbless bits joined to the clause they belong to: a destination or a list after a verb
  ("lay the table: a plate and a mug"), a topic said before its verb ("the pot from the bench,
  put it in the shed"), the addressee ("Engine bay crew: extinguisher!"); time phrases dropped
  ("before the concert").
- Clauses that only say something marked as statements ("... before it gets to the keyboard"),
  a gerund that opens the task as its topic ("Swapping the wheel: take the tyre down...").
- Where the speaker says they are ("im in seat 2"), for infer.py to tell who is asking.
- References across clauses: "the other one", "everything from the shelf".
"""

from __future__ import annotations

from protocol import names as N

from ..world import WorldState
from . import descriptions, wordnet
from . import lexicon as L
from .clauses import OBJ_MATCH, PLACE_MATCH, Scorer, split_trailing_place
from .clauses import views as clause_views
from .spans import ClauseView, Scored, Span
from .words import AT_PREPS, DEST_PREPS, SOURCE_PREPS, is_spill, name_words


def read(task: str, state: WorldState, scorer: Scorer, requester: str | None) -> list[ClauseView]:
    """The task's clause views, scored, merged and resolved against each other."""
    views = clause_views(task, state, requester)
    for v in views:
        for s in v.spans:
            scorer.score_span(s)
        split_trailing_place(v, scorer)
        for s in v.spans:
            if not s.objects and not s.places:
                scorer.score_span(s)
        _join_of(v, scorer)
        descriptions.resolve(v, scorer)
    views = _merge(views)
    _mark_statements(views)
    _resolve_others(views, state, scorer)
    for v in views:
        _resolve_everything(v, state)
    _resolve_rest(views, state)
    _mark_topics(views)
    return views


def speaker_place(views: list[ClauseView]) -> str | None:
    """"im in seat 2", "I'm at the reading table": the one workspace the speaker says they are at."""
    said = {s.places[0].name for v in views for s in v.spans if s.speaker and s.place_score >= 0.9
            and N.is_workspace(s.places[0].name)}
    return next(iter(said)) if len(said) == 1 else None


def _mark_topics(views: list[ClauseView]) -> None:
    """"Swapping the wheel: take the tyre down...": a gerund that opens the task, with a request
    after it, is its topic, no action."""
    for k, v in enumerate(views):
        if v.verb and v.tokens[0].endswith("ing") and v.verb not in L.TRANSPORT_VERBS and \
                _gerund_of(v.tokens[0], v.verb) and any(w.verb for w in views[k + 1:]):
            v.verb = v.skill = v.action = None


def _gerund_of(word: str, verb: str) -> bool:
    db = wordnet.default("verb")
    return L.verb_stem(word) == verb or bool(db and verb in db.lemmas(word))


def _mark_statements(views: list[ClauseView]) -> None:
    for v in views:
        if v.subordinate and v.tokens[:1] in (["it"], ["they"]) and v.verb in L.TRANSPORT_VERBS:
            v.statement = True  # "mop it up before it gets to the keyboard": what it does
    for v, nxt in zip(views, views[1:], strict=False):
        if v.verb is None and not (v.need or v.requester or v.pronoun) and nxt.pronoun and nxt.verb:
            v.statement = True  # "That old hinge on the bench, take the screws out of it": a topic


def _resolve_others(views: list[ClauseView], state: WorldState, scorer: Scorer) -> None:
    """"notes 1 to seat 2 and the other one to seat 1", "the other notes, not notes 1": an
    object of the kind named (or of the kind named before, for "one") that the task does not
    name elsewhere."""
    spans = [s for v in views for s in v.spans]
    named = {s.objects[0].name for s in spans if s.objects and s.obj_score >= 0.9
             and not set(s.words) & L.OTHER_WORDS}
    before: list[str] = []
    for s in spans:
        if set(s.words) & L.OTHER_WORDS and not s.person:
            kind = [w for w in s.words if w not in L.OTHER_WORDS and not w.isdigit()]
            if not kind:  # "the other one": another of what was named just before
                kind = [w for o in before[-1:] for w in name_words(o) if not w.isdigit()]
            pool = [o for o in state.objects if o not in named]
            found = [c for c in scorer.rank(kind, pool) if c.score >= OBJ_MATCH] if kind else []
            if found:
                s.objects = [Scored(c.name, max(c.score, 0.9)) for c in found]
        elif s.objects and s.obj_score >= OBJ_MATCH:
            before.append(s.objects[0].name)


_EVERYTHING = L._w("everything stuff things items")


def _resolve_everything(view: ClauseView, state: WorldState) -> None:
    """"put everything from the shelf on seat 1": every object (not a spill) standing where the
    clause's source phrase says."""
    sources = [s.places[0].name for s in view.spans if s.prep in SOURCE_PREPS | AT_PREPS
               and s.places and s.place_score >= PLACE_MATCH and N.is_workspace(s.places[0].name)]
    # "everything on the bench except the orchid"
    but = {s.objects[0].name for s in view.spans if s.prep == "not" and s.obj_score >= 0.9}
    for s in view.spans:
        if s.prep is None and s.words and set(s.words) <= _EVERYTHING and sources[:1]:
            here = [o for o in state.objects if state.workspace_of(state.where(o)) == sources[0]
                    and not is_spill(o) and o not in but]
            if here:
                s.objects, s.plural = [Scored(o, 0.9) for o in here], True


def _resolve_rest(views: list[ClauseView], state: WorldState) -> None:
    """"clear the potting bench except for the orchid: the rest goes to the shed": every object
    (not a spill) on the first workspace the task names, but those it names and the last place
    of the clause (where the rest goes)."""
    kinds = {id(v.spans[s.index + 1]) for v in views for s in v.spans if s.words[:1] == ["rest"]
             and s.index + 1 < len(v.spans) and v.spans[s.index + 1].prep is None
             and v.spans[s.index + 1].obj_score >= 0.9}  # "the rest of the notes"
    named = {s.objects[0].name for v in views for s in v.spans if s.obj_score >= 0.9 and not s.person
             and id(s) not in kinds}
    for v in views:
        for s in v.spans:
            if s.prep is not None or s.words[:1] != ["rest"]:
                continue
            goes = [t.places[0].name for t in v.spans if t.index > s.index and t.place_score >= 0.9]
            places = [t.places[0].name for w in views for t in w.spans if t.place_score >= 0.9
                      and not t.person and N.is_workspace(t.places[0].name)
                      and t.places[0].name not in goes[-1:]]
            # the place said right after it first: "the rest of the notes on the shelf go ..."
            after = [t.places[0].name for t in v.spans if t.index > s.index and t.prep in AT_PREPS
                     and t.place_score >= 0.9 and N.is_workspace(t.places[0].name)]
            places = [p for p in after if p not in goes[-1:]][:1] + places
            kind = v.spans[s.index + 1] if s.index + 1 < len(v.spans) and id(v.spans[s.index + 1]) in kinds \
                else None
            of_kind = {c.name for c in kind.objects if c.score >= 0.9} if kind is not None else None
            here = [o for o in state.objects if places and o not in named and not is_spill(o)
                    and state.workspace_of(state.where(o)) == places[0] and (of_kind is None or o in of_kind)]
            if here:
                s.objects, s.plural = [Scored(o, 0.9) for o in here], True
                if kind is not None:
                    kind.objects, kind.places = [], []  # said as the rest's kind, no objects of its own


_PARTS = frozenset(L.PART_WORDS["unwrap"] + L.PART_WORDS["unscrew"])  # a lock is the object itself


def part_only(span: Span) -> bool:
    """A span naming only a part ("the screws", "the lid", "the shrink wrap": its head) that
    its best object is not named by."""
    return bool(span.words) and (set(span.words) <= _PARTS or span.words[-1] in _PARTS) and \
        bool(span.objects) and not set(span.words) & set(name_words(span.objects[0].name))


def _join_of(view: ClauseView, scorer: Scorer) -> None:
    """"on the shelf of science": one place phrase when the two name a workspace together."""
    for a, b in zip(view.spans, view.spans[1:], strict=False):
        if b.prep == "of" and a.prep is not None and a.words and b.words:
            both = scorer.rank(a.words + b.words, scorer.spaces)
            if both and both[0].score >= 0.9 and both[0].score > a.place_score:
                a.words, a.places, b.words, b.objects, b.places = a.words + b.words, both, [], [], []
    view.spans = [s for s in view.spans if s.words]
    for i, s in enumerate(view.spans):
        s.index = i


def elliptic(view: ClauseView) -> bool:
    """"take the toner out of the printer and store in the cupboard": a verb with only a
    destination acts on the objects said before."""
    return view.verb in L.TRANSPORT_VERBS and L.verb_stem(view.tokens[0]) == view.verb \
        and any(s.prep in DEST_PREPS and s.place_score >= PLACE_MATCH for s in view.spans)


def _names_object(s: Span) -> bool:
    return s.prep is None and not s.person and s.obj_score >= OBJ_MATCH and \
        s.obj_score >= s.place_score - 0.05 and not part_only(s)


def _topic(v: ClauseView) -> bool:
    """A verbless clause that names an object and asks nothing by itself."""
    return v.verb is None and not (v.need or v.requester or v.statement or v.subordinate) and \
        any(s.prep is None and not s.person for s in v.spans)


def _merge(views: list[ClauseView]) -> list[ClauseView]:
    """A verbless bit joins the clause before: place words ("(operating room)") as its
    destination, and the objects of "lay the table: a plate and a mug" as its objects."""
    merged: list[ClauseView] = []
    for v in views:
        if merged and merged[-1].spans and all(s.person for s in merged[-1].spans) and \
                merged[-1].verb is None and not merged[-1].need:
            # "Engine bay crew: extinguisher, quick!": whom the request is addressed to
            v.spans = merged.pop().spans + v.spans
            for i, s in enumerate(v.spans):
                s.index = i
        elif merged and _topic(merged[-1]) and v.verb is not None and not v.statement and \
                not any(_names_object(s) for s in v.spans):
            # "the pot from the bench, put it in the shed", "the hair dryer bring me": what is
            # acted on is said first
            v.spans = merged.pop().spans + v.spans
            for i, s in enumerate(v.spans):
                s.index = i
        verbless = v.verb is None and not v.need and not v.requester and not v.pronoun
        if verbless and v.subordinate and merged:
            continue  # "polish it up before the concert": when, not what
        has_objects = any(s.obj_score >= OBJ_MATCH and s.obj_score >= s.place_score for s in v.spans)
        prev_objects = merged and any(s.obj_score >= OBJ_MATCH and s.obj_score >= s.place_score
                                      for s in merged[-1].spans)
        more = v.tokens[:1] in (["and"], ["also"]) and merged and merged[-1].verb is not None
        # (a bit with no object is a destination only of a clause that does or asks something:
        # "I'm only visiting today. The small black thing with buttons..." is no place)
        if merged and verbless and ((not has_objects and (merged[-1].verb or merged[-1].need
                                                          or not merged[-1].statement)) or more or (
                not prev_objects and merged[-1].verb and not elliptic(merged[-1]))):
            for s in v.spans:
                s.index = len(merged[-1].spans)
                s.prep = s.prep or (None if has_objects else "to")
                merged[-1].spans.append(s)
            continue
        merged.append(v)
    return merged
